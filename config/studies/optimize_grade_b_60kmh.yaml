# The self-powered design search of the README (issue 13): grade B at 60 km/h, the default car.
#   suspension-regen optimize config/studies/optimize_grade_b_60kmh.yaml --out DIR
set:
  road_profile.grade: B
  road_profile.speed_kmh: 60.0
  sim.duration_s: 60.0
design:
  active_controller.mode: [regen, semi_skyhook, semi_groundhook, active_skyhook, active_lqr, energy_aware]
  active_controller.energy_aware_law: [skyhook, lqr]
  active_controller.skyhook_damping_n_s_per_m: [100.0, 8000.0]
  active_controller.groundhook_damping_n_s_per_m: [0.0, 4000.0]
  active_controller.passive_damping_n_s_per_m: [0.0, 3000.0]
  active_controller.force_limit_n: [200.0, 3000.0]
  linkage_generator.gear_ratio: [5.0, 40.0]
seeds: 2
trials: 300
population: 24
root_seed: 0
