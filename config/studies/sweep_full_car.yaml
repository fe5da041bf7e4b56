# An example sweep of the whole car: the full car with its body on grade C, over the rear
# corners' parallel damping (both rear corners together) and the body's pitch inertia, two road
# seeds a point.
#   suspension-regen sweep config/studies/sweep_full_car.yaml --out DIR
vehicle: full_car.yaml
set:
  sim.duration_s: 30.0
  road_profile.grade: C
  road_profile.speed_kmh: 60.0
grid:
  vehicle.body.pitch_inertia_kg_m2: [1800.0, 2400.0]
zip:
  rear_left.quarter_car.parasitic_damping_n_s_per_m: [100.0, 400.0]
  rear_right.quarter_car.parasitic_damping_n_s_per_m: [100.0, 400.0]
seeds: 2
root_seed: 0
