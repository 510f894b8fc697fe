"""One variant's row of the sweep table, and the table's columns.

Columns, in order: ``variant`` (its number, from 0), each PATH as written (file
units), ``assembles`` (true, false, or empty when undecided or in error),
``mobility``, ``error`` (empty when solved; an undecided solve's reason starts
``undecided:``), then per joint ``JOINT.full``, ``JOINT.span`` (the total measure of
its set, file units; 0 for isolated values), ``JOINT.arcs`` (its set as JSON text,
``[[lo, hi], ...]`` in file units, ``null`` for an unbounded end) and
``JOINT.exact`` and ``JOINT.proved`` (false for a set that is tested, not proved),
and last ``seconds`` (the solve's time).
"""

from __future__ import annotations

import json
import math
import time

from ..mechanism.errors import LinkageError, located
from ..mechanism.model import Mechanism
from ..show import report
from ..solving import budget

#: the columns that are not parameters or joints
FIRST = ("variant",)
VERDICT = ("assembles", "mobility", "error")
JOINT_FIELDS = ("full", "span", "arcs", "exact", "proved")
LAST = ("seconds",)


def columns(paths: list[str], joints: list[str]) -> list[str]:
    """The table's columns (``paths`` as written, ``joints`` in the file's order)."""
    per_joint = [f"{j}.{f}" for j in joints for f in JOINT_FIELDS]
    return [*FIRST, *paths, *VERDICT, *per_joint, *LAST]


def arrow_schema(paths: list[str], joints: list[str]):
    """The pyarrow schema of the table (every column nullable)."""
    import pyarrow as pa

    types = {"variant": pa.int64(), "assembles": pa.bool_(), "mobility": pa.int64(),
             "error": pa.string(), "seconds": pa.float64()}
    kinds = {"full": pa.bool_(), "span": pa.float64(), "arcs": pa.string(), "exact": pa.bool_(),
             "proved": pa.bool_()}
    fields = []
    for name in columns(paths, joints):
        field = name.rpartition(".")[2]
        if name in types:
            kind = types[name]
        elif name in paths:
            kind = pa.float64()
        else:
            kind = kinds[field]
        fields.append(pa.field(name, kind))
    return pa.schema(fields)


def solve_variant(template, number: int, values, seconds: float | None,
                  memory: int | None) -> dict:
    """The row of variant ``number`` (values at the template's paths): solved within the
    budget; an invalid or unsupported variant, a spent budget or an internal error is a
    row with its ``error``."""
    from ..solving import solver

    row: dict = {"variant": number, **dict(zip(template.paths, map(float, values)))}
    start = time.perf_counter()
    try:
        mechanism = template.mechanism(values)
        with budget.limited(seconds, memory):
            solution = solver.solve(mechanism)
    except budget.BudgetSpent as exc:
        return _error_row(row, f"undecided: {exc}", start)
    except LinkageError as exc:
        return _error_row(row, located(template.file, exc), start)
    except Exception as exc:  # an internal error fails this variant alone
        return _error_row(row, f"internal error: {type(exc).__name__}: {exc}", start)
    row.update(_solution_fields(mechanism, solution))
    row["seconds"] = time.perf_counter() - start
    return row


def _error_row(row: dict, message: str, start: float) -> dict:
    row.update({"assembles": None, "mobility": None, "error": message,
                "seconds": time.perf_counter() - start})
    return row


def _solution_fields(mechanism: Mechanism, solution) -> dict:
    known = solution.assembles or bool(solution.undecided)
    fields: dict = {
        "assembles": None if solution.undecided else bool(solution.assembles),
        "mobility": solution.mobility,
        "error": f"undecided: {solution.undecided}" if solution.undecided else "",
    }
    for result in solution.joints:
        joint, feasible = result.joint, result.feasible
        name = joint.name
        if not known:
            fields.update({f"{name}.full": False, f"{name}.span": 0.0, f"{name}.arcs": "[]",
                           f"{name}.exact": True, f"{name}.proved": True})
            continue
        isolated = report.kind(result) == "isolated values"
        fields[f"{name}.full"] = bool(solution.assembles and feasible.is_full())
        fields[f"{name}.span"] = 0.0 if isolated else report.to_units(
            feasible.measure(), joint, mechanism.units)
        fields[f"{name}.arcs"] = json.dumps([
            [None if math.isinf(v) else report.to_units(v, joint, mechanism.units)
             for v in piece] for piece in feasible])
        fields[f"{name}.exact"] = bool(result.exact)
        fields[f"{name}.proved"] = not result.tested
    return fields


def blank(row: dict, paths: list[str], joints: list[str]) -> dict:
    """``row`` with every column present (None where it has no value)."""
    return {name: row.get(name) for name in columns(paths, joints)}
