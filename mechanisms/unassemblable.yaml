name: links too short to close
units: deg
description: >
  A spherical four-bar whose ground link (90 degrees) is longer than the
  three other links together (10 + 15 + 20): no configuration closes.
joints: {p: {}, q: {}, r: {}, s: {}}
loops:
  - links:
      - {joint: p, twist: 10}
      - {joint: q, twist: 15}
      - {joint: r, twist: 20}
      - {joint: s, twist: 90}
expect:
  assembles: false
