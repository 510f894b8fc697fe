"""The ``linkage sweep`` and ``linkage plot-sweep`` commands (registered by ``cli``).

Exit codes: 0 the sweep completed (whatever the variants' verdicts: each row has
its own); 2 bad usage (a PATH that is not a number of the file, a range that
cannot be read, a folder that holds another sweep) or an invalid FILE.
"""

from __future__ import annotations

import os
import sys
from pathlib import Path

import click
from rich.console import Console
from rich.text import Text

from ..mechanism.errors import LinkageError
from ..solving import budget

#: rows of the selection shown under --where (all of them are in selected.csv)
SHOWN = 20
FORMATS = (".png", ".svg", ".pdf")


def _fail(message: str) -> None:
    click.echo(f"error: {message}", err=True)
    sys.exit(2)


@click.command()
@click.argument("file", type=click.Path(dir_okay=False))
@click.option("--vary", "varies", multiple=True, required=True, metavar="PATH=LO..HI:N",
              help="A number of FILE (keys joined by dots, list items [i]) and N evenly spaced "
                   "values from LO to HI (file units); repeatable: the grid of all of them.")
@click.option("--samples", type=click.IntRange(min=1), default=None,
              help="Draw this many variants (Latin hypercube over the --vary ranges, written "
                   "PATH=LO..HI) instead of the grid.")
@click.option("--seed", type=int, default=0, show_default=True, help="Seed of --samples.")
@click.option("--out", "out", type=click.Path(file_okay=False), required=True,
              help="Folder of the results (results.parquet, results.csv); a rerun with the "
                   "same sweep goes on where it stopped.")
@click.option("--where", "where", metavar="CONDITION",
              help="Print the variants that meet it, best first, and write selected.csv, "
                   "e.g. \"rocker.span >= 60 and crank.full\".")
@click.option("--plot", "plots", multiple=True, metavar="COLUMN",
              help="Also write DIR/COLUMN.png over the parameters; repeatable.")
@click.option("--jobs", type=click.IntRange(min=1), default=None,
              help="Worker processes of the local pool (default: the CPUs).")
@click.option("--scheduler", metavar="tcp://HOST:PORT",
              help="Run on this Dask scheduler's cluster instead (pip install 'linkage-cli[cluster]').")
@click.option("--chunk", type=click.IntRange(min=1), default=None,
              help="Variants per task (default: about 1/100 of them, at most 250).")
@click.option("--budget", "budget_seconds", type=click.FloatRange(min=0, min_open=True),
              default=budget.DEFAULT_SECONDS, show_default=True,
              help="Seconds each variant's solve may work; past them it is a row, undecided.")
@click.option("--memory", "memory_gb", type=click.FloatRange(min=0, min_open=True), default=None,
              help="Memory ceiling of each local worker in GB (default: half the machine's, "
                   "shared by the --jobs); a variant reaching it is a row, undecided.")
def sweep(file: str, varies: tuple[str, ...], samples: int | None, seed: int, out: str,
          where: str | None, plots: tuple[str, ...], jobs: int | None, scheduler: str | None,
          chunk: int | None, budget_seconds: float, memory_gb: float | None) -> None:
    """Solve every variant of FILE over ranges of its numbers; one row a variant.

    \b
    Examples:
      linkage sweep mechanisms/planar-crank-rocker.yaml \\
        --vary 'loops[0].links[1].length=3..6:31' --vary 'loops[0].links[3].length=3..5:21' \\
        --out sweep/ --where "rocker.span >= 60 and crank.full" --plot rocker.span
      linkage sweep FILE --vary 'joints.rocker.limits[1]=120..180' --samples 500 --out s/

    Writes DIR/results.parquet and DIR/results.csv: the parameters, assembles, mobility,
    error, and per joint JOINT.full, JOINT.span, JOINT.arcs (JSON), JOINT.exact.
    Exit code 0: the sweep completed (each variant's verdict is in its row); 2: bad usage
    or an invalid FILE.
    """
    from . import run as sweep_run
    from .variants import parse_vary

    jobs = jobs or os.cpu_count() or 1
    memory = int(memory_gb * 2**30) if memory_gb else budget.default_memory() // jobs
    try:
        parameters = [parse_vary(v, grid=samples is None) for v in varies]
        plan = sweep_run.plan(file, parameters, out, samples, seed, chunk, budget_seconds,
                              None if scheduler else memory)
        plan.store.open()
        condition = _condition(where, plan)
        for column in plots:
            _plot_column_known(column, plan)
    except LinkageError as exc:
        _fail(str(exc))
    from ..show.console import out as console

    table, solved, seconds = _run_with_progress(plan, jobs, scheduler)
    rows = table.to_pylist()
    _summary(console, plan, rows, solved, seconds)
    if condition is not None:
        _selection(console, plan, rows, condition)
    for column in plots:
        from .figures import plot_column

        path = plot_column(plan.store.manifest, table, column,
                           Path(out) / f"{_file_name(column)}.png", where)
        console.print(f"wrote {path}")


def _condition(where: str | None, plan):
    if not where:
        return None
    from . import rows as sweep_rows
    from .query import Condition

    return Condition(where, sweep_rows.columns(plan.store.paths, plan.store.joints))


def _plot_column_known(column: str, plan) -> None:
    from ..mechanism import spec
    from . import rows as sweep_rows

    names = sweep_rows.columns(plan.store.paths, plan.store.joints)
    if column not in names:
        hint = spec.suggest(column, names)
        raise LinkageError(f"--plot {column!r}: no such column" + (f": {hint}" if hint else ""))


def _file_name(column: str) -> str:
    return "".join(c if c.isalnum() or c in "._-" else "_" for c in column)


def _run_with_progress(plan, jobs: int, scheduler: str | None):
    """``run.run`` with a rich progress bar on a terminal (stderr)."""
    from rich.progress import BarColumn, MofNCompleteColumn, Progress, TimeRemainingColumn

    from . import run as sweep_run

    err = Console(stderr=True)
    total = len(plan.values)
    already = sum(len(j.numbers) for j in plan.jobs if j.chunk in plan.store.done())
    progress = Progress("{task.description}", BarColumn(), MofNCompleteColumn(),
                        TimeRemainingColumn(), console=err, transient=True, auto_refresh=False,
                        disable=not err.is_terminal)
    with progress:
        task = progress.add_task("solving variants", total=total, completed=already)

        def advance(n: int) -> None:
            progress.advance(task, n)
            progress.refresh()

        try:
            return sweep_run.run(plan, jobs, scheduler, on_progress=advance)
        except KeyboardInterrupt:
            click.echo(f"stopped: the finished chunks are in {plan.store.out}; the same command "
                       "goes on from there", err=True)
            sys.exit(130)
        except OSError as exc:  # a scheduler that cannot be reached
            _fail(f"--scheduler {scheduler}: {exc}")
        except ImportError as exc:
            _fail(f"--scheduler needs dask and distributed ({exc}): "
                  "python -m pip install 'linkage-cli[cluster]'")


def _summary(console: Console, plan, rows: list[dict], solved: int, seconds: float) -> None:
    yes = sum(r["assembles"] is True for r in rows)
    no = sum(r["assembles"] is False for r in rows)
    errors = sum(bool(r["error"]) for r in rows)
    earlier = len(rows) - solved
    console.print(Text(
        f"{len(rows)} variants of {plan.work.file}: {yes} assemble, {no} cannot, "
        f"{errors} with an error or undecided ({solved} solved in {seconds:.1f} s"
        + (f", {earlier} from an earlier run" if earlier else "") + ")"))
    console.print(Text(f"wrote {plan.store.out / 'results.parquet'} and "
                       f"{plan.store.out / 'results.csv'}"))


def _selection(console: Console, plan, rows: list[dict], condition) -> None:
    import pyarrow.csv as pcsv
    from rich.table import Table

    chosen = condition.select(rows)
    rank = condition.ranking()
    order = f", best first by {rank[0]}" if rank else ""
    console.print(Text(f"{len(chosen)} of {len(rows)} variants meet {condition.text!r}{order}"))
    if chosen:
        named = [c for c in condition.columns.values() if c in rows[0] and c not in
                 ("variant", *plan.store.paths)]
        shown = ["variant", *plan.store.paths, *[c for c in named if _mentioned(c, condition)]]
        table = Table(show_edge=False)
        for c in shown:
            table.add_column(c, justify="right")
        for r in chosen[:SHOWN]:
            table.add_row(*[_cell(r[c]) for c in shown])
        console.print(table)
        if len(chosen) > SHOWN:
            console.print(Text(f"... and {len(chosen) - SHOWN} more"))
    path = plan.store.out / "selected.csv"
    pcsv.write_csv(plan.store.table(chosen), path)
    console.print(Text(f"wrote {path}"))


def _mentioned(column: str, condition) -> bool:
    import ast

    return any(ast.unparse(n) == column for n in ast.walk(condition.tree)
               if isinstance(n, (ast.Name, ast.Attribute, ast.Subscript)))


def _cell(value) -> str:
    if value is None:
        return ""
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, float):
        return f"{value:.6g}"
    return str(value)


@click.command("plot-sweep")
@click.argument("folder", type=click.Path(file_okay=False, exists=True))
@click.argument("column")
@click.option("-o", "--output", type=click.Path(dir_okay=False),
              help="Image to write (.png, .svg or .pdf; default FOLDER/COLUMN.png).")
@click.option("--where", metavar="CONDITION", help="Mark the variants that meet it.")
@click.option("--x", "x", metavar="PATH", help="The parameter along the horizontal axis.")
@click.option("--y", "y", metavar="PATH", help="The parameter along the vertical axis.")
def plot_sweep(folder: str, column: str, output: str | None, where: str | None, x: str | None,
               y: str | None) -> None:
    """Plot COLUMN of the sweep in FOLDER over its parameters.

    \b
    Examples:
      linkage plot-sweep sweep/ rocker.span --where "rocker.span >= 60 and crank.full"
      linkage plot-sweep sweep/ crank.full -o crank-full.svg

    A line over one parameter, a heat map over two (a scatter plot for --samples); with
    more, choose --x and --y (each point then shows the largest value over the others).
    Exit code 0: written; 2: bad usage or not a sweep folder.
    """
    from .figures import plot_column
    from .store import read_results

    path = Path(output) if output else Path(folder) / f"{_file_name(column)}.png"
    if path.suffix.lower() not in FORMATS:
        _fail(f"-o {path}: expected a .png, .svg or .pdf file")
    try:
        manifest, table = read_results(folder)
        written = plot_column(manifest, table, column, path, where, x, y)
    except LinkageError as exc:
        _fail(str(exc))
    click.echo(f"wrote {written}")
