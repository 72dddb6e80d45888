name: s
domain: {min: [0, 0, 0], max: [4, 4, 4]}
particles: {density: 2, generate: {count: 3, radius: 0.5, seed: -0}}
time: {dt: 1, end: 0.1}
