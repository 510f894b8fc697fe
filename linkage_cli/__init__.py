"""linkage: exact assembly of closed kinematic chains with limited-range joints.

The library, without the command line::

    from linkage_cli import load, solve, to_json

    mechanism = load("mechanisms/spherical-four-bar.yaml")   # or loads(yaml_text)
    solution = solve(mechanism, fix={"crank": 0.7})            # radians
    solution.assembles, solution.mobility, solution.witness
    for result in solution.joints:
        print(result.joint.name, result.feasible.arcs, result.exact)
    to_json(solution)                                           # the solve --json document

``load``/``loads`` raise ``MechanismFileError`` (file, line, column, what was expected)
for an invalid file; ``solve`` raises ``UnsupportedMechanism`` for a mechanism outside
what the method solves.  Both derive from ``LinkageError``.

Sub-packages, one direction of imports: ``geometry`` (one equation) <- ``mechanism``
(the model, the file, the reductions of loops to equations) <- ``solving`` (the
stages of a solve) <- ``show`` (tables, JSON, checks, figures) <- ``sweep`` and ``cli``.
"""

from __future__ import annotations

from .mechanism.errors import LinkageError, MechanismFileError, UnsupportedMechanism
from .mechanism.spec import load, loads

__all__ = ["LinkageError", "MechanismFileError", "UnsupportedMechanism", "load", "loads",
           "solve", "to_json"]


def solve(mechanism, fix=None, precision: float = 1e-9):
    """Every joint's reachable set, a verified witness and the mobility
    (``solving.solver.solve``; ``fix``: joint name -> value in radians or length units)."""
    from .solving.solver import solve as solve_mechanism

    return solve_mechanism(mechanism, fix, precision)


def to_json(solution) -> dict:
    """The ``solve --json`` document of a solution (radians; ``show.report``)."""
    from .show.report import solution_json

    return solution_json(solution)
