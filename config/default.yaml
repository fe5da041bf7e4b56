# Default run: the project's energy-fed suspension on an ISO 8608 grade B road at 40 km/h.
# The paper's linkage and generator, clutch locked so the machine can push as well as
# brake, driven by an inverter from a 48 V supercapacitor: LQR while the capacitor
# holds energy (above 42 V), semi-active harvesting below 36 V. `suspension-regen ride` compares it
# with the passive car (`active_controller.mode: passive`) at Table 3's speeds.
# A ROS 2 params file: `/**` holds the keys every node shares, `/**/NODE` each node its own
# (matching the node under any namespace, /suspension by default).
/**:
  ros__parameters:
    sim:
      rate_hz: 1000.0
      duration_s: 60.0
      exchange: sequential

/**/road_profile:
  ros__parameters:
    profile: iso8608
    grade: B
    speed_kmh: 40.0
    seed: 1
    cutoff_spatial_frequency_per_m: 0.011

/**/quarter_car:
  ros__parameters:
    body_mass_kg: 320.0
    wheel_mass_kg: 45.0
    spring_stiffness_n_per_m: 22000.0
    damping_n_s_per_m: 1500.0
    parasitic_damping_n_s_per_m: 100.0
    tire_stiffness_n_per_m: 200000.0

/**/active_controller:
  ros__parameters:
    mode: energy_aware
    energy_aware_law: lqr
    lqr_body_accel_weight: 1.0
    lqr_travel_weight_per_s4: 1000.0
    lqr_tire_weight_per_s4: 1000.0
    lqr_force_weight_per_kg2: 3.0e-7
    force_limit_n: 2000.0
    spend_above_voltage_v: 42.0
    harvest_below_voltage_v: 36.0
    skyhook_damping_n_s_per_m: 3000.0
    groundhook_damping_n_s_per_m: 1000.0
    passive_damping_n_s_per_m: 300.0

# The energy chain (used when active_controller.mode is not passive): the paper's
# prototype linkage and generator (generator values identified from Table 2, as in
# prototype.yaml) installed at a 0.3 lever (a lower rotor speed per travel keeps the
# back-EMF within what the bus can oppose), feeding a 10 F, 48 V supercapacitor.
/**/linkage_generator:
  ros__parameters:
    rod_length_m: 0.14
    anchor_radius_m: 0.035
    rod_diameter_m: 0.005
    operating_angle_deg: 90.0
    min_angle_deg: 30.0
    max_angle_deg: 150.0
    stroke_ratio: 0.3
    end_stop_stiffness_n_per_m: 200000.0
    end_stop_damping_n_s_per_m: 2000.0
    gear_ratio: 20.0
    gear_efficiency: 0.9
    clutch: locked
    one_way_engages_on: compression
    rotor_inertia_kg_m2: 1.0e-5
    bearing_friction_n_m: 0.002
    pole_pairs: 4
    emf_constant_v_s_per_rad: 0.2781
    phase_resistance_ohm: 2.0
    phase_inductance_h: 0.1082
    diode_forward_drop_v: 0.7
    electrical_model: phase_resolved
    inverter_switch_resistance_ohm: 0.05
    inverter_current_limit_a: 5.0
    inverter_min_bus_voltage_v: 5.0
    inverter_inertia_compensation: 1.0

/**/rectifier_supercap:
  ros__parameters:
    capacitance_f: 10.0
    esr_ohm: 0.05
    leakage_resistance_ohm: 10000.0
    rated_voltage_v: 48.0
    initial_voltage_v: 46.0
    load_resistance_ohm: 1000.0
