"""The shipped examples, loaded and solved once per test session (solves of loops
of equations take seconds; several test modules check the same solution)."""

from functools import cache
from pathlib import Path

from linkage_cli.mechanism import spec
from linkage_cli.solving.solver import solve

EXAMPLES = Path(__file__).resolve().parents[1] / "mechanisms"


@cache
def solved(name):
    """(mechanism, solution) of ``mechanisms/<name>.yaml``."""
    mech = spec.load(EXAMPLES / f"{name}.yaml")
    return mech, solve(mech)
