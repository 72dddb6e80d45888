name: s
domain: {min: [0, 0, 0], max: [4, 4, 4]}
particles: {density: 2, list: [[2, 2, 1, 0.5]]}
time: {dt: 0.01, steps: 5}
protocol: [{name: a, set: {[x]: 1}, until: {steps: 2}}]
