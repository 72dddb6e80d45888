# input/stress_lid.yaml scaled to 10 000 grains (the 600 grains of 12^3 scaled by (10000/600)^(1/3): 31^3), grown
# faster (growth_rate 0.01); tolerance 1e-3. For bench/verlet_skin.py (docs/PERFORMANCE.md, issue 15).
name: stress_lid_10k
domain: {min: [0, 0, 0], max: [31, 31, 50], periodic: [x, y]}
particles:
  density: 1
  generate: {count: 10000, radius: 0.5, solid_fraction: 0.60, seed: 11, region_min: [0, 0, 0], region_max: [31, 31, 31], growth_rate: 0.01}
walls:
  - {name: floor, point: [0, 0, 0], normal: [0, 0, 1]}
  - {name: lid, point: [0, 0, 31], normal: [0, 0, -1], stress: 0.1}
contact: {friction: 0.3}
solver: {tolerance: 1e-3, max_iterations: 2000}
time: {dt: 0.05, steps: 1000}
output: {every: 100}
