name: planar double-rocker four-bar (Grashof)
units: deg
description: >
  Ground 4, links 3 and 3.5 at the ground pivots, coupler 1.5: Grashof
  (s + l = 5.5 < p + q = 6.5) with the shortest link opposite the ground, so
  neither ground pivot turns fully while the coupler turns fully relative to
  both rockers.
joints:
  left: {}
  top_left: {}
  top_right: {}
  right: {}
loops:
  - name: four-bar
    links:
      - {joint: left, length: 3}
      - {joint: top_left, length: 1.5}
      - {joint: top_right, length: 3.5}
      - {joint: right, length: 4}
expect:
  assembles: true
  witness: true
  joints:
    top_left: {full: true}
    top_right: {full: true}
    left: {reaches: 90}
