"""The package's layout holds: imports run one way (geometry <- mechanism <- solving <-
show <- sweep, cli), no module imports itself back through others, and a module over
about 500 lines says in its docstring why; the library API is what the README shows."""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

PACKAGE = Path(__file__).resolve().parents[1] / "linkage_cli"
LAYERS = ["geometry", "mechanism", "solving", "show", "sweep", "cli"]


def modules() -> dict[str, Path]:
    out = {}
    for path in PACKAGE.rglob("*.py"):
        parts = path.relative_to(PACKAGE.parent).with_suffix("").parts
        name = ".".join(parts[:-1] if parts[-1] == "__init__" else parts)
        out[name] = path
    return out


def imports(name: str, path: Path, known) -> set[str]:
    """The package's modules that ``name`` imports, at any depth of its code."""
    package = name if path.name == "__init__.py" else name.rpartition(".")[0]
    found = set()
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.ImportFrom) and node.level:
            base = package.split(".")[: len(package.split(".")) - (node.level - 1)]
            target = ".".join(base + ([node.module] if node.module else []))
            for alias in node.names:
                if f"{target}.{alias.name}" in known:
                    found.add(f"{target}.{alias.name}")
                elif target in known:
                    found.add(target)
    return found - {name}


def layer(name: str) -> int:
    parts = name.split(".")
    return LAYERS.index(parts[1]) if len(parts) > 1 and parts[1] in LAYERS else -1


def test_imports_run_one_way_and_never_in_a_cycle():
    known = modules()
    graph = {m: imports(m, p, known) for m, p in known.items()}
    upward = [(m, t) for m, ts in graph.items() for t in ts
              if layer(m) >= 0 and layer(t) > layer(m)]
    assert upward == []
    # no cycle: a depth-first search finds no module on its own path
    state: dict[str, int] = {}

    def visit(m: str, path: list[str]) -> None:
        state[m] = 1
        for t in graph[m]:
            assert state.get(t) != 1, " -> ".join([*path, m, t])
            if t not in state:
                visit(t, [*path, m])
        state[m] = 2

    for m in graph:
        if m not in state:
            visit(m, [])


@pytest.mark.parametrize("name, path", sorted(modules().items()))
def test_a_long_module_says_why(name, path):
    lines = len(path.read_text().splitlines())
    assert lines <= 600, f"{name} has {lines} lines"
    if lines > 500:
        assert "500 lines" in (ast.get_docstring(ast.parse(path.read_text())) or "")


def test_the_library_api_loads_solves_and_reports(tmp_path):
    import linkage_cli
    from linkage_cli import LinkageError, MechanismFileError, load, loads, solve, to_json

    solution = solve(load("mechanisms/spherical-four-bar.yaml"), fix={"crank": 0.7})
    assert solution.assembles and solution.mobility == 0
    document = to_json(solution)
    assert document["assembles"] is True and [j["name"] for j in document["joints"]] == [
        "crank", "elbow", "wrist", "rocker"]
    assert callable(linkage_cli.solve)  # the function, not the solving sub-package
    with pytest.raises(MechanismFileError, match=r"loops \(line 3, column 8\)") as error:
        loads("name: x\njoints: {a: {}}\nloops: 3\n", "bad.yaml")
    assert isinstance(error.value, LinkageError)
