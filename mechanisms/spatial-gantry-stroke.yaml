name: gantry with a limited stroke (the paper's section 9.1, with a slider limit)
units: deg
description: >
  The three-slider gantry of spatial-three-sliders.yaml with slider x limited
  to [-0.7, 0].  Its rotations are rigid (two configurations, x = -0.9186 and
  x = -0.5799); the stroke keeps the second, exactly.  A limit on a slider of
  a loop whose rotations move gives an enclosure instead (docs/method.md).
joints:
  x: {type: prismatic, limits: [-0.7, 0]}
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
    x: {within: [-0.6, -0.55]}
    r1: {within: [85.8, 85.9]}
