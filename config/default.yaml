# Default run: the passive quarter car on an ISO 8608 grade B road at 40 km/h.
# A ROS 2 params file: `/**` holds the keys every node shares, each node its own.
/**:
  ros__parameters:
    sim:
      rate_hz: 1000.0
      duration_s: 60.0

road_profile:
  ros__parameters:
    profile: iso8608
    grade: B
    speed_kmh: 40.0
    seed: 1
    cutoff_spatial_frequency_per_m: 0.011

quarter_car:
  ros__parameters:
    body_mass_kg: 320.0
    wheel_mass_kg: 45.0
    spring_stiffness_n_per_m: 22000.0
    damping_n_s_per_m: 1500.0
    tire_stiffness_n_per_m: 200000.0

active_controller:
  ros__parameters:
    mode: passive
