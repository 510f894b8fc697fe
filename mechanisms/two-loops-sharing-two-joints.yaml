name: two spherical loops sharing two joints
units: deg
description: >
  A four-bar loop and a five-joint loop that share the joints `a` and `b`.
  The equations form a cycle through both shared joints, so the sets are
  found by propagation with splitting (an enclosure, backed by witnesses)
  rather than in closed form; `linkage solve` says how tight each end is.
joints:
  a: {limits: [20, 160]}
  b: {}
  c: {}
  d: {}
  e: {}
  f: {limits: [200, 340]}
  g: {}
loops:
  - name: four-bar
    links:
      - {joint: a, twist: 40}
      - {joint: b, twist: 65}
      - {joint: c, twist: 50}
      - {joint: d, twist: 70}
  - name: five-joint
    links:
      - {joint: a, twist: 55}
      - {joint: b, twist: 45}
      - {joint: e, twist: 60}
      - {joint: f, twist: 50}
      - {joint: g, twist: 75}
expect:
  assembles: true
  joints:
    a: {reaches: 90}
    # f really spans [214.39, 292.65] (least squares agrees); the enclosure
    # reaches down to 210.1: it proves `within`, and a verified configuration `reaches`
    f: {within: [210, 293], reaches: 250}
  witness: true
