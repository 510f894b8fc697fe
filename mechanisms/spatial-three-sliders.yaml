name: spatial loop with three prismatic joints (the paper's section 9.1)
units: deg
description: >
  Three sliders x, y, z along mutually perpendicular axes (no revolute joint
  between them, so their directions span space in every configuration) and
  three revolute joints.  Every solution of the spherical indicatrix (the
  loop without its translations: here a rigid spherical triangle, two
  configurations) extends to the loop, the slider values following from a
  linear system.
joints:
  x: {type: prismatic}
  y: {type: prismatic}
  z: {type: prismatic}
  r1: {}
  r2: {}
  r3: {}
loops:
  - name: gantry
    links:
      - {joint: x, twist: 90}
      - {joint: y, angle: 90, twist: 90}
      - {joint: z, twist: 40}
      - {joint: r1, offset: 0.3, length: 1, twist: 60}
      - {joint: r2, length: 0.8, twist: 50}
      - {joint: r3, offset: 0.5, twist: 70}
expect:
  assembles: true
  witness: true
  joints:
    r2: {within: [115, 245]}
    x: {within: [-1, -0.5]}
