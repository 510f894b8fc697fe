name: single loop of Fig. 4 (Celaya & Torras 1994)
units: rad
description: >
  The rotation equation whose mapping M_15 the paper draws in Fig. 4.
  All joints unlimited: t1 and t5 have two arcs each, t2..t4 rotate fully.
joints: {t1: {}, t2: {}, t3: {}, t4: {}, t5: {}}
loops:
  - name: fig4
    equation: "Rx(t1) Rz(4.5) Rx(t2) Rz(3.5) Rx(t3) Rz(6.1) Rx(t4) Rz(1.1) Rx(t5) Rz(1.8) = I"
expect:
  assembles: true
  joints:
    t2: {full: true}
    t3: {full: true}
    t4: {full: true}
    t1: {covers: [1.6, 2.7], within: [1.5, 4.8]}
    t5: {covers: [1.4, 2.6], within: [1.3, 5.0]}
  witness: true
