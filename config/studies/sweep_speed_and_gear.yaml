# An example sweep: the energy-fed default over speed and gear ratio, three road seeds a point.
#   suspension-regen sweep config/studies/sweep_speed_and_gear.yaml --out DIR
set:
  sim.duration_s: 60.0
grid:
  road_profile.speed_kmh: [40.0, 60.0, 80.0]
  linkage_generator.gear_ratio: {from: 10.0, to: 30.0, count: 3}
seeds: 3
root_seed: 0
