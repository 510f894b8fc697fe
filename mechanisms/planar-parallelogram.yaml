name: planar parallelogram four-bar (change point)
units: deg
description: >
  Opposite links equal (2, 1, 2, 1): s + l = p + q, a change-point
  mechanism.  Every joint turns fully; twice a turn all four links lie on one
  line (a flat, singular configuration) where the parallelogram and the
  anti-parallelogram branches meet.
joints:
  a: {}
  b: {}
  c: {}
  d: {}
loops:
  - name: parallelogram
    links:
      - {joint: a, length: 2}
      - {joint: b, length: 1}
      - {joint: c, length: 2}
      - {joint: d, length: 1}
expect:
  assembles: true
  witness: true
  joints:
    a: {full: true}
    b: {full: true}
    c: {full: true}
    d: {full: true}
