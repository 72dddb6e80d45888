name: s
domain: {min: [0, 0, 0], max: [4, 4, 4]}
particles: {density: 2, list: [[2, 2, 1, 0.5]]}
solver: {seed: -0}
time: {dt: 1, end: 0.1}
