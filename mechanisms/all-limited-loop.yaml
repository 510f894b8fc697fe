name: spherical five-joint loop with every joint limited
units: deg
joints:
  a: {limits: [100, 260]}
  b: {limits: [300, 80]}      # through 0
  c: {limits: [40, 160]}
  d: {limits: [40, 160]}
  e: {limits: [250, 20]}      # through 0
loops:
  - links:
      - {joint: a, twist: 50}
      - {joint: b, twist: 70}
      - {joint: c, twist: 40}
      - {joint: d, twist: 65}
      - {joint: e, twist: 55}
expect:
  assembles: true
  joints:
    b: {within: [300, 80]}
  witness: true
