name: loop of three rotation equations (Celaya & Torras 1994, Fig. 8)
units: rad
description: >
  The paper's Fig. 8: three spherical loops in a cycle, each sharing one
  angle with the next (t31 -> t12 -> t23 -> t31). The globally compatible
  values of the cut variable t31 are the fixed points of its Succ mapping.
joints:
  t31: {}
  t12: {}
  t23: {}
  v1: {}
  v2: {}
  v3: {}
  v4: {}
  v5: {}
  v6: {}
loops:
  - name: E1
    equation: "Rx(t31 + pi) Rz(5.2) Rx(v1) Rz(3.3) Rx(v2) Rz(4.7) Rx(t12) Rz(2.6)"
  - name: E2
    equation: "Rx(t12) Rz(1.8) Rx(v3) Rz(2.6) Rx(v4) Rz(2.6) Rx(t23) Rz(1.5)"
  - name: E3
    equation: "Rx(t23) Rz(2.3) Rx(v5) Rz(2.6) Rx(v6) Rz(3.8) Rx(t31 + pi) Rz(2.1)"
expect:
  # four isolated fixed points of t31 (2.3991, 2.8747, 3.4085, 3.8841 rad),
  # each also found by least squares in tests/test_graph.py
  assembles: true
  joints:
    t31: {within: [2.39, 3.89], reaches: 2.8747327635}
  witness: true
