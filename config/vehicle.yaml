# A whole car (`simulate --vehicle`): four corners of the default energy-fed suspension on one
# two-track ISO 8608 road (the corner config's grade, speed and seed), the rear wheels a
# wheelbase behind the front ones. Each corner may override any corner key (not the road's).
vehicle:
  corner_config: default.yaml
  wheelbase_m: 2.7
  track_width_m: 1.5
  corners:
    front_left: {}
    front_right: {}
    rear_left: {quarter_car.body_mass_kg: 280.0}
    rear_right: {quarter_car.body_mass_kg: 280.0}
