name: planar crank-rocker four-bar
units: deg
description: >
  Ground 4, crank 1.5, coupler 4.5, rocker 3.5: s + l = 6 < p + q = 7.5 and
  the shortest link (the crank) is beside the ground, so the crank turns
  fully and the rocker swings between the two positions where crank and
  coupler line up.  The rocker pivot's stop [0, 180] keeps one assembly mode.
joints:
  crank: {}
  elbow: {}
  wrist: {}
  rocker: {limits: [0, 180]}
loops:
  - name: four-bar
    links:
      - {joint: crank, length: 1.5}
      - {joint: elbow, length: 4.5}
      - {joint: wrist, length: 3.5}
      - {joint: rocker, length: 4}
expect:
  assembles: true
  witness: true
  joints:
    crank: {full: true}
    elbow: {full: true}
    rocker: {covers: [74, 133.4], within: [73.9, 133.5]}
