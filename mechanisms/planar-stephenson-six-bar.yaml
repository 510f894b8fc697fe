name: planar Stephenson six-bar
units: deg
description: >
  A Stephenson chain: the ternary links (the ground, with pivots o1, o2, o4,
  and the coupler, with joints a, b, c) are not joined to each other.  A
  four-bar (o1, a, b, o2) and a five-bar (o2, b, c, d, o4) share two joints,
  o2 and b: a cycle of loops, so the sets are enclosures found by splitting
  (o1, a and b tight to 1e-6; c, d and o4 up to 5 degrees too wide at an
  end, as `linkage solve` reports).  The output pivot o4 has stops.
joints:
  o1: {}
  a: {}
  b: {}
  o2: {}
  c: {}
  d: {}
  o4: {limits: [40, 120]}
loops:
  - name: four-bar
    links:
      - {joint: o1, length: 1}
      - {joint: a, length: 3}
      - {joint: b, length: 2.6}
      - {joint: o2, length: 3}
  - name: five-bar
    links:
      - {joint: -o2, angle: 200, length: 2.6}
      - {joint: -b, angle: 120, length: 1.5}
      - {joint: c, length: 2.5}
      - {joint: d, length: 2}
      - {joint: o4, length: 2.5}
expect:
  assembles: true
  witness: true
  joints:
    # o4 really spans [80.81, 120] (least squares agrees); the enclosure reaches
    # down to 77.85: it proves `within`, and a verified configuration `reaches`
    o4: {reaches: 100, within: [77.8, 120]}
    o1: {within: [62.5, 172.9]}
