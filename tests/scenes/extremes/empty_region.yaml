# Extremes (tests/scenes/test_extremes.py): 8 grains in one corner of a domain a thousand times
# their extent in each direction: nearly all of the domain is empty.
name: extremes_empty_region
domain: {min: [0, 0, 0], max: [2000, 2000, 2000]}
gravity: [0, 0, -1]
particles:
  density: 1
  generate: {count: 8, radius: 0.4, seed: 1, region_min: [0, 0, 0], region_max: [4, 4, 4]}
walls:
  - {name: floor, point: [0, 0, 0], normal: [0, 0, 1]}
time: {dt: 0.01, steps: 20}
output: {every: 5}
