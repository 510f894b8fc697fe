name: RSSR spatial four-bar (crank, two ball joints, rocker)
units: deg
description: >
  A crank and a rocker on skew axes, joined by a rod with a ball joint at each
  end: the classic spatial four-bar.  Each ball joint is three revolutes whose
  axes meet at its centre (ball1_1, ball1_2, ball1_3): ball1_2 is the angle
  between the rod and the crank pin's axis, held within 150 degrees by the
  socket ('cone').  The rod may spin about its own line without moving
  anything else: that idle motion is reported and not counted, so the
  mobility is 1 (ball2_1, the spin, is held at 0).  Neighbouring axes meet, so
  the loop is solved through slightly deformed loops: its sets are tested,
  not proved, and the checks ask what verified configurations prove.
joints:
  crank: {}
  ball1: {type: spherical, cone: 150}
  ball2: {type: spherical}
  rocker: {limits: [90, 130]}
loops:
  - name: rssr
    links:
      - {joint: crank, length: 1.0, twist: 90}
      - {joint: ball1, offset: 3.0}
      - {joint: ball2, length: 2.0, twist: 90}
      - {joint: rocker, offset: 1.5, length: 2.5, twist: 60}
expect:
  assembles: true
  witness: true
  joints:
    rocker: {reaches: 110}
