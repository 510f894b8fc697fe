name: general 6R loop (ten assembly modes, five within the stops)
units: deg
description: >
  A closed loop of six revolute joints, every link with an offset, a length and
  a twist: no three translations make a triangle, so the loop is solved whole,
  as the inverse kinematics of a general six-joint arm closed on itself (one
  eigenvalue problem, Raghavan-Roth).  Without stops it has ten assembly modes;
  the stops on t1 and t4 keep five.  The loop is rigid (mobility 0): each
  joint's set is its values in those five configurations.
joints:
  t1: {limits: [100, 250]}
  t2: {}
  t3: {}
  t4: {limits: [0, 215]}
  t5: {}
  t6: {}
loops:
  - name: 6R
    links:
      - {joint: t1, offset: -0.7, length: 2.0, twist: 91}
      - {joint: t2, offset: 0.4, length: 0.5, twist: 75}
      - {joint: t3, offset: -1.1, length: 0.7, twist: 128}
      - {joint: t4, offset: -1.2, length: 1.9, twist: 132}
      - {joint: t5, offset: -0.4, length: 0.6, twist: 107}
      - {joint: t6, offset: -0.7, length: 1.1, twist: 64}
expect:
  assembles: true
  witness: true
  joints:
    t1: {within: [140, 248]}
    t4: {within: [23, 211]}
    t2: {within: [32, 339]}
