name: spatial six-bar (Celaya & Torras 1994, section 10)
units: rad
description: >
  The paper's spatial example: a 7R loop with offsets along six joint axes.
  Merging translations in pairs leaves three (1.136, 1.040, 0.976), a
  triangle, so the loop becomes a loop of three rotation equations sharing
  the auxiliary angles a, b, c.  The fixed points of a form [1.832, 4.451].
joints: {t1: {}, t2: {}, t3: {}, t4: {}, t5: {}, t6: {}, t7: {}}
loops:
  - name: main
    links:
      - {joint: t1, offset: 0.5, twist: 2*pi/3}
      - {joint: t2, offset: 1.3, twist: pi/3}
      - {joint: t3, offset: 0.7, twist: 5*pi/9}
      - {joint: t4, offset: 0.9, twist: 4*pi/9}
      - {joint: t5, offset: 1.5, twist: 7*pi/9}
      - {joint: t6, offset: 1.0, twist: pi/4}
      - {joint: t7, twist: pi/3}
expect:
  assembles: true
  witness: true
  joints:
    t5: {within: [1.56, 4.72]}
