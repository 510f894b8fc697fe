name: five revolute joints and a slider (a rigid spatial loop)
units: deg
description: >
  The general 6R loop with its second joint replaced by a slider along that
  joint's axis: one loop of five revolute joints and one prismatic joint,
  rigid (mobility 0).  With the slider fixed at a value the five revolute
  joints are a 5R problem, solved as a 6R with one virtual joint; the slider
  is scanned over its stroke, and Newton on the whole loop runs from every
  near miss.  Without limits it has six assembly modes; the stroke
  [-2.4, 2.0] keeps five.  Tested, not proved.
joints:
  t1: {}
  d: {type: prismatic, limits: [-2.4, 2.0]}
  t3: {}
  t4: {}
  t5: {}
  t6: {}
loops:
  - name: 5R-P
    links:
      - {joint: t1, offset: -0.7, length: 2.0, twist: 91}
      - {joint: d, offset: 0.4, length: 0.5, twist: 75}
      - {joint: t3, offset: -1.1, length: 0.7, twist: 128}
      - {joint: t4, offset: -1.2, length: 1.9, twist: 132}
      - {joint: t5, offset: -0.4, length: 0.6, twist: 107}
      - {joint: t6, offset: -0.7, length: 1.1, twist: 64}
expect:
  assembles: true
  witness: true
