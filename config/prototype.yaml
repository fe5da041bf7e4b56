# The paper's prototype on its bench (section 5, Table 2): the rig's crank drives the
# linkage directly (stroke ratio 1), the bridge feeds a 50 ohm load and no capacitor.
# `suspension-regen bench` runs it; `suspension-regen identify` fitted the
# linkage_generator values marked "identified" to Table 2.
/**:
  ros__parameters:
    sim:
      rate_hz: 1000.0
      duration_s: 10.0

/**/road_profile:
  ros__parameters:
    profile: sine
    sine_amplitude_m: 0.007

/**/linkage_generator:
  ros__parameters:
    rod_length_m: 0.14
    anchor_radius_m: 0.035
    rod_diameter_m: 0.005
    operating_angle_deg: 90.0
    min_angle_deg: 20.0
    max_angle_deg: 165.0
    stroke_ratio: 1.0
    gear_ratio: 20.0
    gear_efficiency: 0.9
    clutch: one_way
    one_way_engages_on: compression
    rotor_inertia_kg_m2: 1.0e-5
    bearing_friction_n_m: 0.002
    pole_pairs: 4
    emf_constant_v_s_per_rad: 0.2781  # identified
    phase_resistance_ohm: 2.0
    phase_inductance_h: 0.1082  # identified
    diode_forward_drop_v: 0.7
    electrical_model: phase_resolved

/**/rectifier_supercap:
  ros__parameters:
    capacitance_f: 0.0
    rated_voltage_v: 32.0
    initial_voltage_v: 12.0
    load_resistance_ohm: 50.0

/**/active_controller:
  ros__parameters:
    mode: regen
