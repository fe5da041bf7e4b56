# A whole car with its body (`simulate --vehicle config/full_car.yaml`): the shipped vehicle's
# corners and two-track road under a rigid body in heave, pitch and roll (model.full_car).
# The body's figures are those of a typical 1.2 t saloon, not the paper's (it tests one corner):
# centre of mass 1.26 m behind the front axle (each front corner carries 320 kg of it, each rear
# one 280 kg), pitch inertia 0.96 M a b, roll inertia 0.74 M t^2 / 4, the driver's seat 0.2 m
# ahead of the centre of mass and 0.37 m to its left.
vehicle:
  corner_config: default.yaml
  wheelbase_m: 2.7
  track_width_m: 1.5
  body:
    mass_kg: 1200.0
    pitch_inertia_kg_m2: 2100.0
    roll_inertia_kg_m2: 500.0
    cg_behind_front_axle_m: 1.26
    seat_ahead_of_cg_m: 0.2
    seat_left_of_cg_m: 0.37
  corners:
    front_left: {}
    front_right: {}
    rear_left: {}
    rear_right: {}
