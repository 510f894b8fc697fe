name: cyclohexane ring (C-C 1.526, bond angle 109.5°)
units: deg
description: >
  The carbon ring as a 6R loop: each bond is a joint axis, the torsion about
  it the joint variable (plus 180°, so that a joint's value is the usual
  dihedral angle), consecutive bonds at the tetrahedral bond angle (twist
  180 - 109.5 = 70.5°) and meeting at the atoms (no link lengths).  Merging
  the bond translations in pairs leaves a triangle.  The ring has two rigid
  chair conformations (isolated solutions) and one flexible family of boat
  and twist-boat forms.
joints:                 # torsions, shown from -180 to 180 degrees
  w1: {display: signed}
  w2: {display: signed}
  w3: {display: signed}
  w4: {display: signed}
  w5: {display: signed}
  w6: {display: signed}
loops:
  - name: ring
    links:
      - {joint: w1, offset: 1.526, twist: 70.5}
      - {joint: w2, offset: 1.526, twist: 70.5}
      - {joint: w3, offset: 1.526, twist: 70.5}
      - {joint: w4, offset: 1.526, twist: 70.5}
      - {joint: w5, offset: 1.526, twist: 70.5}
      - {joint: w6, offset: 1.526, twist: 70.5}
expect:
  assembles: true
  witness: true
  joints:
    # exact over the rigid cut: w1 turns through [-70.56, 70.56] without a hole
    w1: {covers: [-70, 70], within: [-70.7, 70.7]}
    w4: {reaches: 59.93}
