"""Every shipped example's ``solve --json`` document, less ``seconds``, is the one recorded
in ``tests/snapshots/``: a refactoring that changes any answer, to the last bit, fails here.

When an answer is meant to change, rewrite the snapshots and review their diff:

    python -m tests.test_snapshots
"""

from __future__ import annotations

import json
import os
from pathlib import Path

import pytest
from click.testing import CliRunner

from linkage_cli.cli import main

ROOT = Path(__file__).resolve().parents[1]
SNAPSHOTS = Path(__file__).resolve().parent / "snapshots"
EXAMPLES = sorted(p.name for p in (ROOT / "mechanisms").glob("*.yaml"))


def document(name: str) -> dict:
    """``linkage solve mechanisms/NAME --json`` (run from the repository), less seconds."""
    here = os.getcwd()
    os.chdir(ROOT)
    try:
        result = CliRunner().invoke(main, ["solve", f"mechanisms/{name}", "--json"])
    finally:
        os.chdir(here)
    doc = json.loads(result.output)
    doc.pop("seconds")
    return doc


#: examples whose sets come from seconds of sweeps (general 7R loops and the loops that
#: move like them): their snapshots run with ``-m slow``; in the default suite their
#: sets are checked against oracles (tests/test_mobile_loop.py, test_overconstrained.py,
#: test_compound.py) and their expect blocks by ``linkage check mechanisms/`` in .ci/run
SWEPT = {"spatial-7r-loop.yaml", "cycloheptane.yaml", "bricard-line-symmetric.yaml",
         "rssr.yaml", "rsur.yaml"}


@pytest.mark.parametrize("name", [pytest.param(n, marks=pytest.mark.slow) if n in SWEPT else n
                                  for n in EXAMPLES])
def test_the_shipped_example_solves_to_its_snapshot(name):
    recorded = json.loads((SNAPSHOTS / name.replace(".yaml", ".json")).read_text())
    assert document(name) == recorded


def test_every_shipped_example_has_a_snapshot():
    assert sorted(p.stem for p in SNAPSHOTS.glob("*.json")) == [n[:-5] for n in EXAMPLES]


if __name__ == "__main__":
    for example in EXAMPLES:
        path = SNAPSHOTS / example.replace(".yaml", ".json")
        path.write_text(json.dumps(document(example), indent=1, ensure_ascii=False) + "\n")
        print(f"wrote {path.relative_to(ROOT)}")
