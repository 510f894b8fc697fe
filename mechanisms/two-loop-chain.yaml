name: two spherical four-bars in series (a chain of two loops)
units: deg
description: >
  The first four-bar's rocker pivot drives a second four-bar: the loops
  share the joint `rocker`, so the mechanism is a chain of two rotation
  equations (solved exactly by the double pass). The output pivot has
  stops, which limit what the first crank may do.
joints:
  crank: {}
  elbow: {}
  wrist: {}
  rocker: {limits: [80, 150]}
  elbow2: {}
  wrist2: {}
  output: {limits: [40, 120]}
loops:
  - name: first
    links:
      - {joint: crank, twist: 20}
      - {joint: elbow, twist: 60}
      - {joint: wrist, twist: 45}
      - {joint: rocker, twist: 70}
  - name: second
    links:
      - {joint: rocker, twist: 35}
      - {joint: elbow2, twist: 55}
      - {joint: wrist2, twist: 50}
      - {joint: output, twist: 60}
expect:
  assembles: true
  joints:
    crank: {full: true}
    rocker: {within: [84, 143]}
    output: {within: [61, 81.1], covers: [62, 80]}
  witness: true
