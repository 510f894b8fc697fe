name: general 7R loop with every joint limited
units: deg
description: >
  A closed loop of seven revolute joints, every link with an offset, a length
  and a twist: one degree of freedom, and no triangle of translations, so the
  loop is solved whole.  Fixing any joint leaves a six-joint loop, solved by one
  eigenvalue problem; the ends of each joint's set are its own stops, values
  where another joint meets a stop, or folds (where the joint turns back along
  the motion), each located to 1e-9 and each gap between them decided by a
  solve at its middle.  Every joint has stops.  The sets are tested, not
  proved ("proved": false: a piece of the motion narrower than one step of
  every joint's sweep would be missed), so the checks below ask what a
  verified configuration proves: each value is reached, found by fixing the
  joint there (a six-joint loop, solved exactly).
joints:
  q1: {limits: [40, 160]}
  q2: {limits: [60, 170]}
  q3: {limits: [150, 280]}
  q4: {limits: [-40, 80]}
  q5: {limits: [90, 200]}
  q6: {limits: [30, 150]}
  q7: {limits: [200, 320]}
loops:
  - name: 7R
    links:
      - {joint: q1, offset: 0.61, length: 0.35, twist: 138}
      - {joint: q2, offset: 0.62, length: 0.36, twist: 131}
      - {joint: q3, offset: 0.03, length: 1.5, twist: 77}
      - {joint: q4, offset: -0.43, length: 1.08, twist: 89}
      - {joint: q5, offset: -0.89, length: 0.58, twist: 111}
      - {joint: q6, offset: -0.23, length: 0.82, twist: 37}
      - {joint: q7, offset: -0.18, length: 1.47, twist: 97}
expect:
  assembles: true
  witness: true
  joints:
    q1: {reaches: 100}
    q4: {reaches: 0}
    q5: {reaches: 145}
