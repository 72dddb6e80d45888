# A protocol of three phases with analytic ends (tests/scenes/test_protocol.py): one grain
# thrown up at 1 under gravity 1 until its kinetic energy falls to that of speed 0.505 (after 50
# steps of 0.01: v = 1 - n g dt), a lid lowered at 0.5 until its position (p . n = -z) reaches -4
# (z = 4, one unit in 200 steps), then the lid at rest and the time step doubled for a time of 0.5
# (25 steps), the time going on from where the first time step left it.
name: protocol_lid
domain: {min: [0, 0, 0], max: [4, 4, 6]}
gravity: [0, 0, -1]
particles:
  density: 1
  list: [[2, 2, 1, 0.5, 0, 0, 1]]
walls:
  - {name: floor, point: [0, 0, 0], normal: [0, 0, 1]}
  - {name: lid, point: [0, 0, 5], normal: [0, 0, -1]}
time: {dt: 0.01, steps: 1000}
output: {every: 1000}
protocol:
  - name: throw
    until: {kinetic_energy: 0.066767}   # 0.5 m 0.505^2 with m = pi / 6: 0.0667666..
  - name: lower
    set: {walls.lid.velocity: [0, 0, -0.5]}
    until: {wall: lid, position: -4}
  - name: rest
    set: {walls.lid.velocity: [0, 0, 0], time.dt: 0.02}
    until: {time: 0.5}
