name: line-symmetric Bricard 6R (a six-joint loop that moves)
units: deg
description: >
  Six revolute joints whose links repeat after three (lengths, offsets and
  twists of links 4-6 equal those of links 1-3): a loop of six revolute
  joints is rigid in general, but this one moves, with one degree of
  freedom, through configurations symmetric about a line (t4 = t1, t5 = t2,
  t6 = t3).  It is recognised by its closure losing rank and solved as a
  loop that moves.  A stop on t1.
joints:
  t1: {limits: [30, 250]}
  t2: {}
  t3: {}
  t4: {}
  t5: {}
  t6: {}
loops:
  - name: bricard
    links:
      - {joint: t1, offset: 0.3, length: 1.0, twist: 40}
      - {joint: t2, offset: -0.4, length: 1.5, twist: 70}
      - {joint: t3, offset: 0.6, length: 0.8, twist: 110}
      - {joint: t4, offset: 0.3, length: 1.0, twist: 40}
      - {joint: t5, offset: -0.4, length: 1.5, twist: 70}
      - {joint: t6, offset: 0.6, length: 0.8, twist: 110}
expect:
  assembles: true
  witness: true
  joints:
    t3: {reaches: 180}
    t4: {reaches: 100}
