name: planar Watt six-bar (two four-bars stacked)
units: deg
description: >
  A Watt I chain: the ground and the rocker are ternary links joined at the
  rocker pivot.  The first four-bar (crank 1, coupler 3.2, rocker 2.5,
  ground 3) is a crank-rocker; the rocker's other arm (2) drives a second
  four-bar (coupler 3, output 2.5, ground 2.8) whose output pivot has stops.
  The loops share the rocker pivot, a chain of two loops: solved exactly.
  The second loop passes the rocker pivot the other way round (`-rocker`),
  turned by the 150° between the two arms of the ternary links.
joints:
  crank: {}
  elbow: {}
  wrist: {}
  rocker: {}
  elbow2: {}
  wrist2: {}
  output: {limits: [60, 140]}
loops:
  - name: input four-bar
    links:
      - {joint: crank, length: 1}
      - {joint: elbow, length: 3.2}
      - {joint: wrist, length: 2.5}
      - {joint: rocker, length: 3}
  - name: output four-bar
    links:
      - {joint: -rocker, angle: 150, length: 2}
      - {joint: elbow2, length: 3}
      - {joint: wrist2, length: 2.5}
      - {joint: output, length: 2.8}
expect:
  assembles: true
  witness: true
  joints:
    crank: {full: true}
    rocker: {covers: [81, 133.8], within: [80.8, 134]}
    output: {covers: [103.1, 139.9], within: [103, 140]}
