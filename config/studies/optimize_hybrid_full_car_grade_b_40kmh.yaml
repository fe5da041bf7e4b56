# The hybrid question (issue 28): is there a self-powered design that beats the paper's
# inhibition with a dynamic tyre load no worse than the passive car's, once some parallel
# passive damping stays beside the harvester? the shipped full car (every corner alike), grade B at 40 km/h.
#   suspension-regen optimize config/studies/optimize_hybrid_full_car_grade_b_40kmh.yaml --out DIR
# docs/figures.py hybrid runs the eight such specs and answers it (docs/studies.md).
vehicle: full_car.yaml
set:
  road_profile.grade: B
  road_profile.speed_kmh: 40.0
  sim.duration_s: 20.0
design:
  quarter_car.parasitic_damping_n_s_per_m: [0.0, 3000.0]
  active_controller.mode: [regen, semi_skyhook, semi_groundhook, active_skyhook, active_lqr, energy_aware]
  active_controller.energy_aware_law: [skyhook, lqr]
  active_controller.skyhook_damping_n_s_per_m: [100.0, 8000.0]
  active_controller.groundhook_damping_n_s_per_m: [0.0, 4000.0]
  active_controller.passive_damping_n_s_per_m: [0.0, 3000.0]
  active_controller.lqr_body_accel_weight: [0.1, 10.0, log]
  active_controller.lqr_travel_weight_per_s4: [10.0, 100000.0, log]
  active_controller.lqr_tire_weight_per_s4: [10.0, 100000.0, log]
  active_controller.force_limit_n: [200.0, 3000.0]
  linkage_generator.gear_ratio: [5.0, 40.0]
seeds: 2
trials: 144
population: 16
root_seed: 0
