name: offset slider-crank with a limited stroke
units: deg
description: >
  Crank 1, connecting rod 3, the slide line 0.5 from the crank pivot.  The
  slider `stroke` is the block's distance along the line from the foot of the
  perpendicular through the crank pivot: unlimited it would range over
  [sqrt((l-r)^2 - e^2), sqrt((l+r)^2 - e^2)] = [1.936, 3.969] on either side;
  its stops [2.5, 3.9] keep the crank from turning fully.
joints:
  crank: {}
  rod: {}
  pin: {}
  stroke: {type: prismatic, limits: [2.5, 3.9]}
loops:
  - name: slider-crank
    links:
      - {joint: crank, length: 1}
      - {joint: rod, length: 3}
      - {joint: pin}
      - {joint: stroke, slide: length}
      - {angle: 90, length: 0.5}
      - {angle: 90}
expect:
  assembles: true
  witness: true
  joints:
    stroke: {covers: [2.5, 3.9]}
    crank: {reaches: 90, within: [264, 119]}
