name: loop of three rotation equations (Celaya & Torras 1994, Fig. 9)
units: rad
description: >
  The paper's Fig. 9: three spherical loops in a cycle, each sharing one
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
  v7: {}
loops:
  - name: E1
    equation: "Rx(t31 + pi) Rz(5.2) Rx(v1) Rz(3.3) Rx(v2) Rz(4.8) Rx(t12) Rz(2.6)"
  - name: E2
    equation: "Rx(t12) Rz(1.8) Rx(v3) Rz(2.6) Rx(v4) Rz(2.6) Rx(t23) Rz(1.5)"
  - name: E3
    equation: "Rx(t23) Rz(2.3) Rx(v5) Rz(2) Rx(v6) Rz(2.6) Rx(v7) Rz(3.7) Rx(t31 + pi) Rz(2.1)"
expect:
  # Succ(t31) never meets the diagonal: no fixed point (least squares agrees)
  assembles: false
