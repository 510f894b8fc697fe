name: cycloheptane ring (seven torsions, one degree of freedom)
units: deg
description: >
  Seven carbon atoms in a ring: each bond a joint axis (offset the bond
  length 1.526), each twist 180 degrees minus the tetrahedral bond angle
  (109.5 degrees: 1.911135530933790887 rad).  The neighbouring axes meet at
  the atoms, so the ring is solved through slightly deformed rings, each
  configuration then taken onto the true one and checked there.  Every
  torsion ranges over [-104.6, 104.6] degrees; the sets are tested, not
  proved ("proved": false), so the checks below ask only what a verified
  configuration proves: that the torsions reach given values.
joints:
  w1: {display: signed}
  w2: {display: signed}
  w3: {display: signed}
  w4: {display: signed}
  w5: {display: signed}
  w6: {display: signed}
  w7: {display: signed}
loops:
  - name: ring
    links:
      - {joint: w1, offset: 1.526, twist: 70.5000000000}
      - {joint: w2, offset: 1.526, twist: 70.5000000000}
      - {joint: w3, offset: 1.526, twist: 70.5000000000}
      - {joint: w4, offset: 1.526, twist: 70.5000000000}
      - {joint: w5, offset: 1.526, twist: 70.5000000000}
      - {joint: w6, offset: 1.526, twist: 70.5000000000}
      - {joint: w7, offset: 1.526, twist: 70.5000000000}
expect:
  assembles: true
  witness: true
  joints:
    w1: {reaches: 60}
    w4: {reaches: -100}
