name: two spherical loops sharing two joints
units: deg
description: >
  A four-bar loop and a five-joint loop that share the joints `a` and `b`.
  The equations form a cycle through both shared joints; fixing `a` leaves
  both loops rigid, so every set is the image of the closed-form branches
  over a's set, certified (exact, with a verified configuration at each end).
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
    # f spans [214.39, 292.65] (exact over the rigid cut; least squares agrees)
    f: {within: [214, 293], reaches: 250}
    g: {covers: [150, 190]}
  witness: true
