name: RSUR spatial four-bar (crank, ball joint, universal joint, rocker)
units: deg
description: >
  The RSSR's crank and rocker joined by a rod with a ball joint at the crank
  and a universal joint (two perpendicular revolutes, cross_1 and cross_2) at
  the rocker: the universal joint keeps the rod from spinning, so the loop is
  seven revolutes with one degree of freedom.  Each axis of the universal
  joint has its own stops under 'axes'.  Solved through slightly deformed
  loops (neighbouring axes meet): tested, not proved.
joints:
  crank: {}
  ball: {type: spherical}
  cross: {type: universal, axes: [{}, {limits: [40, 140]}]}
  rocker: {}
loops:
  - name: rsur
    links:
      - {joint: crank, length: 1.0, twist: 90}
      - {joint: ball, length: 3.0}
      - {joint: cross, length: 2.0, twist: 90}
      - {joint: rocker, offset: 1.5, length: 2.5, twist: 60}
expect:
  assembles: true
  witness: true
  joints:
    rocker: {reaches: 100}
    cross_2: {reaches: 90}
    crank: {reaches: 300}
