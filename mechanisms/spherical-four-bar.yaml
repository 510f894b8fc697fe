name: spherical four-bar crank-rocker
units: deg
description: >
  Link arcs: crank 20, coupler 60, rocker 45, ground 70 degrees.  The
  crank is the shortest link and 20 + 70 <= 60 + 45, so the crank turns
  fully and the rocker swings.  The rocker pivot has stops at 80 and 150
  degrees, which keep one of the two assembly branches (the rocker swings
  84.1..142.1 degrees in it).
joints:
  crank: {}
  elbow: {}
  wrist: {}
  rocker: {limits: [80, 150]}   # a stop: keeps one assembly branch
loops:
  - name: four-bar
    links:
      - {joint: crank, twist: 20}     # crank link
      - {joint: elbow, twist: 60}     # coupler
      - {joint: wrist, twist: 45}     # rocker link
      - {joint: rocker, twist: 70}    # ground link
expect:
  assembles: true
  joints:
    crank: {full: true}
    rocker: {within: [84, 143], covers: [85, 142], reaches: 100}
  witness: true
