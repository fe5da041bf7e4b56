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
    parasitic_damping_n_s_per_m: 100.0
    tire_stiffness_n_per_m: 200000.0

active_controller:
  ros__parameters:
    mode: passive

# The energy chain (used when active_controller.mode is not passive): the paper's
# prototype linkage and generator (generator values identified from Table 2, as in
# prototype.yaml) installed at a 0.5 lever, feeding a 10 F supercapacitor.
linkage_generator:
  ros__parameters:
    rod_length_m: 0.14
    anchor_radius_m: 0.035
    rod_diameter_m: 0.005
    operating_angle_deg: 90.0
    min_angle_deg: 30.0
    max_angle_deg: 150.0
    stroke_ratio: 0.5
    end_stop_stiffness_n_per_m: 200000.0
    end_stop_damping_n_s_per_m: 2000.0
    gear_ratio: 20.0
    gear_efficiency: 0.9
    clutch: one_way
    one_way_engages_on: compression
    rotor_inertia_kg_m2: 1.0e-5
    bearing_friction_n_m: 0.002
    pole_pairs: 4
    emf_constant_v_s_per_rad: 0.2781
    phase_resistance_ohm: 2.0
    phase_inductance_h: 0.1082
    diode_forward_drop_v: 0.7
    electrical_model: phase_resolved

rectifier_supercap:
  ros__parameters:
    capacitance_f: 10.0
    esr_ohm: 0.05
    leakage_resistance_ohm: 10000.0
    rated_voltage_v: 32.0
    initial_voltage_v: 12.0
    load_resistance_ohm: 100.0
