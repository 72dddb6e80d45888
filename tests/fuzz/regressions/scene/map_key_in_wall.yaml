name: s
domain: {min: [0, 0, 0], max: [4, 4, 4]}
particles: {density: 2, list: [[2, 2, 1, 0.5]]}
time: {dt: 0.01, steps: 5}
walls: [{name: a, point: [0,0,0], normal: [0,0,1], [q]: 1}]
