name: Bennett linkage (a spatial four-bar that moves)
units: deg
description: >
  Four revolute joints with equal opposite links (lengths 1 and sqrt 3,
  twists 30 and 60 degrees, no offsets) and length over sine of twist the
  same for both (1 / sin 30 = sqrt 3 / sin 60 = 2): the one spatial loop of
  four revolute joints that moves, with one degree of freedom.  Its
  input-output relation is tan(t1/2) tan(t2/2) = sin 45 / sin 15, with
  t3 = -t1 and t4 = -t2.  Recognised by its geometry, it is solved in
  closed form: every set is exact.  Stops on t1, t2 and t4.
joints:
  t1: {limits: [20, 200]}
  t2: {limits: [90, 330]}
  t3: {}
  t4: {limits: [60, 250]}
loops:
  - name: bennett
    links:
      - {joint: t1, length: 1.0, twist: 30}
      - {joint: t2, length: 1.7320508075688772, twist: 60}
      - {joint: t3, length: 1.0, twist: 30}
      - {joint: t4, length: 1.7320508075688772, twist: 60}
expect:
  assembles: true
  witness: true
  joints:
    t1: {within: [20, 125], covers: [20, 124.7]}
    t2: {reaches: 150}
    t4: {covers: [187.5, 250]}
