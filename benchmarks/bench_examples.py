"""The shipped examples' solve times, before and after: this checkout against a git revision.

The revision is checked out into a temporary worktree; each example is solved by both
trees, alternately, in fresh processes (``solve --json``, its ``seconds``: the solve
alone, without the interpreter's start), best of ``rounds``.  A ratio above 1 is slower
now.  Examples the revision cannot solve (newer file features) show "-".

Run:  python benchmarks/bench_examples.py [REVISION (default HEAD~1)] [rounds (default 3)]
"""

from __future__ import annotations

import json
import subprocess
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def solve_seconds(tree: Path, example: Path) -> float | None:
    """The ``seconds`` of ``linkage solve --json`` run from ``tree``; None when it fails
    (exit 2: a file the tree does not read) or gives no document."""
    code = f"import sys; sys.path.insert(0, {str(tree)!r}); from linkage_cli.cli import main; main()"
    done = subprocess.run([sys.executable, "-c", code, "solve", str(example), "--json"],
                          capture_output=True, text=True, cwd=tree, timeout=600)
    if done.returncode == 2 or not done.stdout.strip():
        return None
    return float(json.loads(done.stdout)["seconds"])


def best(times: list[float | None]) -> float | None:
    known = [t for t in times if t is not None]
    return min(known) if known else None


def main() -> None:
    revision = sys.argv[1] if len(sys.argv) > 1 else "HEAD~1"
    rounds = int(sys.argv[2]) if len(sys.argv) > 2 else 3
    examples = sorted((ROOT / "mechanisms").glob("*.yaml"))
    with tempfile.TemporaryDirectory() as folder:
        before_tree = Path(folder) / "before"
        subprocess.run(["git", "-C", str(ROOT), "worktree", "add", "--detach", str(before_tree),
                        revision], check=True, capture_output=True)
        try:
            print(f"solve seconds, best of {rounds}: {revision} against this checkout\n")
            print("| example | before | after | after / before |\n|---|---|---|---|")
            for example in examples:
                before, after = [], []
                for _ in range(rounds):
                    before.append(solve_seconds(before_tree, example))
                    after.append(solve_seconds(ROOT, example))
                b, a = best(before), best(after)
                ratio = f"{a / b:.2f}" if a is not None and b else "-"
                shown = [f"{t * 1000:.1f} ms" if t is not None else "-" for t in (b, a)]
                print(f"| {example.name} | {shown[0]} | {shown[1]} | {ratio} |", flush=True)
        finally:
            subprocess.run(["git", "-C", str(ROOT), "worktree", "remove", "--force",
                            str(before_tree)], capture_output=True)


if __name__ == "__main__":
    main()
