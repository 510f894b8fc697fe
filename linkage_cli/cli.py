"""The ``linkage`` command line: thin click commands that call the library and report.

Exit codes: 0 the answer is yes, 1 the answer is no (proved), 2 the command could not do its
job, 3 undecided (neither a verified configuration nor a proof of impossibility).
"""

from __future__ import annotations

import math
import os
import sys
from pathlib import Path

import click
from rich.text import Text

from .mechanism import spec
from .mechanism.errors import LinkageError, located
from .mechanism.expressions import ExpressionError, evaluate
from .show.console import err_console, out
from .solving import budget


def _fail(message: str, debug: bool) -> None:
    """``_error``'s line, then exit 2."""
    _error(message, debug)
    sys.exit(2)


def _error(message: str, debug: bool, file: str = "") -> dict:
    """One unwrapped line on stderr (editors and CI read ``file ... line``), the traceback
    first with ``--debug``; the document of a file that could not be solved."""
    if debug:
        import traceback

        click.echo(traceback.format_exc(), err=True)
    click.echo(f"error: {message}", err=True)
    return {"file": file, "error": message}


def budget_options(command):
    """The options ``--budget`` (seconds) and ``--memory`` (GB) of a command that solves,
    passed on as ``budget_seconds`` and ``memory`` (bytes; the default ceiling filled in)."""
    import functools

    @click.option("--budget", "budget_seconds", type=click.FloatRange(min=0, min_open=True),
                  default=budget.DEFAULT_SECONDS, show_default=True,
                  help="Seconds the command may work (per file); past them it stops, "
                       "undecided (exit 3).")
    @click.option("--memory", "memory_gb", type=click.FloatRange(min=0, min_open=True),
                  default=None, help="Memory ceiling in GB (default: half the machine's); "
                  "reaching it stops the command, undecided (exit 3).")
    @functools.wraps(command)
    def run(*args, memory_gb: float | None, **kwargs):
        memory = int(memory_gb * 2**30) if memory_gb else budget.default_memory()
        return command(*args, memory=memory, **kwargs)

    return run


def budgeted(command):
    """``budget_options``, and the command run within them (``budget.limited``): when
    either is spent it stops with ``undecided: FILE: ...`` on stderr and exit 3."""
    import functools

    @budget_options
    @functools.wraps(command)
    def run(*args, budget_seconds: float, memory: int, **kwargs):
        try:
            with budget.limited(budget_seconds, memory), budget.progress(err_console):
                return command(*args, **kwargs)
        except budget.BudgetSpent as exc:
            click.echo(f"undecided: {kwargs.get('file', '')}: {exc}", err=True)
            sys.exit(3)

    return run


def _displayed(mechanism, angle_range: str):
    """The mechanism with every revolute joint shown in ``angle_range`` (``--range``)."""
    from dataclasses import replace

    return replace(mechanism, joints=tuple(replace(j, display=angle_range) if j.revolute else j
                                           for j in mechanism.joints))


def _parse_fix(mechanism, items: tuple[str, ...]) -> dict[str, float]:
    fixed = {}
    names = [j.name for j in mechanism.joints]
    for item in items:
        name, sep, text = item.partition("=")
        name = name.strip()
        if not sep:
            raise click.BadParameter(f"expected NAME=VALUE, got {item!r}", param_hint="--fix")
        if name not in names:
            hint = spec.suggest(name, names)
            raise click.BadParameter(f"no joint {name!r} in {mechanism.file}" +
                                     (f": {hint}" if hint else ""), param_hint="--fix")
        if name in fixed:
            raise click.BadParameter(f"{name} is fixed twice ({item!r} after an earlier value)",
                                     param_hint="--fix")
        try:
            value = evaluate(text)
        except ExpressionError as exc:
            raise click.BadParameter(f"{item!r}: {exc}", param_hint="--fix") from None
        joint = mechanism.joint(name)
        if joint.revolute and mechanism.units == "deg":
            if spec.mentions_pi(text):
                click.echo(f"warning: --fix {item}: 'pi' in a degree value means "
                           f"{math.pi:.5f} degrees; write 180 or a number of degrees", err=True)
            value = math.radians(value)
        fixed[name] = value
    return fixed


@click.group(context_settings={"help_option_names": ["-h", "--help"]})
@click.version_option(package_name="linkage-cli")
def main() -> None:
    """Exact assembly solver for closed kinematic chains with limited-range joints.

    \b
    Examples:
      linkage solve mechanisms/spherical-four-bar.yaml
      linkage check mechanisms/ --junit report.xml
    """


@main.command()
@click.argument("files", nargs=-1, required=True, metavar="FILE...")
@click.option("--json", "as_json", is_flag=True, help="Print the JSON document instead of the table.")
@click.option("--units", type=click.Choice(["deg", "rad"]), help="Units of the table (default: the file's).")
@click.option("--fix", "fixes", multiple=True, metavar="NAME=VALUE",
              help="Fix a joint at a value (file units); repeatable.")
@click.option("--precision", type=click.FloatRange(1e-9, 0.1), default=1e-9, show_default=True,
              help="Target precision (radians) of sets found by iteration, from 1e-9 (the "
                   "sets' tolerance) to 0.1.")
@click.option("--range", "angle_range", type=click.Choice(["positive", "signed"]), default=None,
              help="Show angles in [0, 360°) or (-180°, 180°] (default: each joint's 'display' "
                   "in the file, else positive); the JSON is always radians in [0, 2*pi).")
@click.option("--plots", "plots_dir", type=click.Path(file_okay=False), default=None,
              help="Also write the Succ plot of every loop of rotation equations and the M_ij map "
                   "of every single-equation loop into this folder (PNG).")
@click.option("--debug", is_flag=True, help="Show tracebacks of errors.")
@budget_options
def solve(files: tuple[str, ...], as_json: bool, units: str | None, fixes: tuple[str, ...],
          precision: float, angle_range: str | None, plots_dir: str | None, debug: bool,
          budget_seconds: float, memory: int) -> None:
    """Reachable set of every joint of the mechanism in each FILE (- reads standard input),
    and a closing configuration.

    \b
    Examples:
      linkage solve mechanisms/spherical-four-bar.yaml
      linkage solve mechanisms/fig4-equation.yaml --units rad --json
      linkage solve mechanisms/spherical-four-bar.yaml --fix crank=40
      linkage solve mechanisms/*.yaml
      cat design.yaml | linkage solve -

    Exit code 0: it assembles; 1: it cannot be assembled (proved); 2: invalid file or usage;
    3: undecided.  With several files: the first of 2, 3, 1 that any file gives, else 0.
    """
    if as_json and units:
        raise click.UsageError("--units sets the table's units; the JSON document is always in "
                               "radians (leave out --units with --json)")
    if len(files) > 1 and (fixes or plots_dir):
        raise click.UsageError("--fix and --plots are of one mechanism: give one FILE with them")
    codes, documents = [], []
    for file in files:
        if len(files) > 1 and not as_json:
            out.print(Text(file, style="bold"))
        code, document = _solve_file(file, as_json, units, fixes, precision, angle_range,
                                     plots_dir, debug, budget_seconds, memory)
        codes.append(code)
        documents.append(document)
    if as_json and (len(files) > 1 or documents[0] is not None):
        import json

        click.echo(json.dumps(documents[0] if len(files) == 1 else documents, indent=2,
                              ensure_ascii=False))
    sys.exit(next((c for c in (2, 3, 1) if c in codes), 0))


def _solve_file(file: str, as_json: bool, units: str | None, fixes: tuple[str, ...],
                precision: float, angle_range: str | None, plots_dir: str | None, debug: bool,
                seconds: float, memory: int) -> tuple[int, dict | None]:
    """One file of ``solve`` within its budget: the table printed (or the JSON document
    returned), messages on stderr; its exit code, never an exit.  An invalid file's
    document is ``{"file": ..., "error": ...}``."""
    from .show import report
    from .solving.solver import solve as solve_mechanism

    mechanism = None
    try:
        with budget.limited(seconds, memory), budget.progress(err_console):
            mechanism = spec.loads(sys.stdin.read(), "<stdin>") if file == "-" else spec.load(file)
            for warning in mechanism.warnings:
                click.echo(f"warning: {warning}", err=True)
            if angle_range:
                mechanism = _displayed(mechanism, angle_range)
            fixed = _parse_fix(mechanism, fixes)
            solution = solve_mechanism(mechanism, fixed, precision)
    except click.BadParameter:
        raise
    except budget.BudgetSpent as exc:
        click.echo(f"undecided: {file}: {exc}", err=True)
        return 3, report.undecided_json(file, mechanism, str(exc))
    except LinkageError as exc:
        return 2, _error(located(file, exc), debug, file)
    except Exception as exc:  # an internal error still gets one clear line
        return 2, _error(f"internal error while solving {file}: {exc!r}", debug, file)
    shown_units = units or mechanism.units
    document = None
    if as_json:
        document = report.solution_json(solution)
        if solution.blocked_by is not None:
            click.echo(report.blocked_message(solution, shown_units), err=True)
    else:
        out.print(report.solution_table(solution, shown_units))
    if plots_dir:
        from .show import figures

        written, skipped = figures.all_plots(mechanism, solution, plots_dir)
        for path in written:
            click.echo(f"wrote {path}", err=True)
        for note in skipped:
            click.echo(f"note: {note}", err=True)
    if solution.undecided:
        click.echo(f"undecided: {file}: {solution.undecided}", err=True)
    return verdict_code(solution), document


#: the formats of pictures and plots (a --sweep is a GIF)
PICTURES = (".png", ".svg", ".pdf")


def _check_output(output: str | None, formats: tuple[str, ...], what: str = "a picture") -> None:
    """A usage error (exit 2) unless ``output`` ends in one of ``formats`` and its folder
    exists (a mistyped folder is not created)."""
    if output is None:
        return
    path = Path(output)
    if path.suffix.lower() not in formats:
        raise click.BadParameter(f"{output}: {what} is written as {' or '.join(formats)}",
                                 param_hint="-o/--output")
    if not path.parent.is_dir():
        raise click.BadParameter(f"{output}: the folder {path.parent} does not exist",
                                 param_hint="-o/--output")


def verdict_code(solution) -> int:
    """0 it assembles (a verified witness), 1 it cannot (proved), 3 undecided."""
    return 3 if solution.undecided else 0 if solution.assembles else 1


@main.command("plot-succ")
@click.argument("file", type=click.Path(dir_okay=False))
@click.option("-o", "--output", type=click.Path(dir_okay=False),
              help="Image to write (.png, .svg or .pdf; default <file stem>-succ.png).")
@click.option("--var", "variable", metavar="NAME", help="The cut variable (default: the solver's choice).")
@click.option("--samples", type=click.IntRange(min=8), default=720, show_default=True,
              help="Resolution of the drawing.")
@click.option("--debug", is_flag=True, help="Show tracebacks of errors.")
@budgeted
def plot_succ(file: str, output: str | None, variable: str | None, samples: int, debug: bool) -> None:
    """Plot the Succ mapping of the loop of rotation equations in FILE (the paper's Figs. 8, 9, 15).

    \b
    Examples:
      linkage plot-succ mechanisms/paper-fig8-loop.yaml
      linkage plot-succ mechanisms/paper-fig8-loop.yaml --var t31 -o fig8.svg

    Prints the cut variable and the path written.  Exit code 2 when the
    mechanism has no loop of rotation equations, or on an invalid file.
    """
    _check_output(output, PICTURES)
    try:
        mechanism = spec.load(file)
        from .show import figures

        path = Path(output or f"{Path(file).stem}-succ.png")
        cut, written = figures.succ_plot(mechanism, path, variable, samples)
    except LinkageError as exc:
        _fail(located(file, exc), debug)
    click.echo(f"cut variable: {cut}")
    click.echo(str(written))


@main.command("plot-map")
@click.argument("file", type=click.Path(dir_okay=False))
@click.option("--from", "source", required=True, metavar="A", help="Joint on the horizontal axis.")
@click.option("--to", "target", required=True, metavar="B", help="Joint on the vertical axis.")
@click.option("-o", "--output", type=click.Path(dir_okay=False),
              help="Image to write (.png, .svg or .pdf; default <file stem>-map-A-B.png).")
@click.option("--samples", type=click.IntRange(min=8), default=360, show_default=True,
              help="Resolution of the drawing.")
@click.option("--debug", is_flag=True, help="Show tracebacks of errors.")
@budgeted
def plot_map(file: str, source: str, target: str, output: str | None, samples: int,
             debug: bool) -> None:
    """Plot the mapping M_AB of one loop equation in FILE (the paper's Figs. 4 and 6).

    \b
    Examples:
      linkage plot-map mechanisms/fig4-equation.yaml --from t1 --to t5

    Prints the path written.  Exit code 2 when A and B are not in one loop, or on an invalid file.
    """
    _check_output(output, PICTURES)
    try:
        mechanism = spec.load(file)
        from .show import figures

        path = Path(output or f"{Path(file).stem}-map-{source}-{target}.png")
        written = figures.map_plot(mechanism, source, target, path, samples)
    except LinkageError as exc:
        _fail(located(file, exc), debug)
    click.echo(str(written))



@main.command()
@click.argument("paths", nargs=-1, required=True, type=click.Path(exists=True))
@click.option("--json", "as_json", is_flag=True, help="Print one JSON document with every file's results.")
@click.option("--junit", type=click.Path(dir_okay=False), help="Also write JUnit XML to this path.")
@click.option("--jobs", type=click.IntRange(min=1), default=None,
              help="Check files in N processes (default: number of CPUs).")
@click.option("--timeout", type=click.FloatRange(min=0, min_open=True), default=None,
              help="Fail a file that takes longer than this many seconds (its process killed).")
@click.option("--budget", "budget_seconds", type=click.FloatRange(min=0, min_open=True),
              default=budget.DEFAULT_SECONDS, show_default=True,
              help="Seconds each file's solve may work; past them it fails alone, undecided.")
@click.option("--memory", "memory_gb", type=click.FloatRange(min=0, min_open=True), default=None,
              help="Memory ceiling of each file's solve in GB (default: half the machine's, "
              "shared by the --jobs); reaching it fails that file alone, undecided.")
def check(paths: tuple[str, ...], as_json: bool, junit: str | None, jobs: int | None,
          timeout: float | None, budget_seconds: float, memory_gb: float | None) -> None:
    """Solve every mechanism file in PATHS (folders: recursive *.yaml/*.yml) and check its expect block.

    \b
    Examples:
      linkage check mechanisms/
      linkage check designs/ --junit linkage.xml --jobs 2 --timeout 60

    A file without an expect block passes when it parses and assembles.
    Exit code 0: everything passed; 1: some assertion or file failed; 2: no mechanism file found
    or bad usage.  Under GitHub Actions each failure is also an ::error annotation.
    """

    from .show import check as batch
    from .show import report

    files = batch.find_files(list(paths))
    if not files:
        click.echo(f"error: no mechanism files (*.yaml, *.yml) in {', '.join(paths)}", err=True)
        sys.exit(2)
    progress = None
    if sys.stderr.isatty() and not as_json:
        from rich.progress import Progress

        progress = Progress(console=err_console, transient=True)
        task = progress.add_task("checking", total=len(files))
        progress.start()
    jobs = jobs or os.cpu_count() or 1
    memory = int(memory_gb * 2**30) if memory_gb else budget.default_memory() // jobs
    try:
        results = batch.run_checks(files, jobs, timeout, budget_seconds, memory,
                                   on_done=(lambda _: progress.advance(task)) if progress else None)
    finally:
        if progress:
            progress.stop()
    failed = [r for r in results if not r.passed]
    if as_json:
        import json

        click.echo(json.dumps({
            "files": [r.to_json() for r in results],
            "passed": len(results) - len(failed),
            "failed": len(failed),
            "seconds": sum(r.seconds for r in results),
        }, indent=2, ensure_ascii=False))
    else:
        out.print(report.check_table(results))
        for block in report.check_failures(results):
            out.print(block)
        out.print(Text(f"{len(results) - len(failed)} passed, {len(failed)} failed"))
    if junit:
        with open(junit, "w", encoding="utf-8") as fh:
            fh.write(batch.junit_xml(results))
    if os.environ.get("GITHUB_ACTIONS") == "true":
        for line in batch.github_annotations(results):
            click.echo(line)
    sys.exit(1 if failed else 0)


@main.command()
@click.argument("file", type=click.Path(dir_okay=False))
@click.option("-o", "--output", type=click.Path(dir_okay=False),
              help="Picture to write (.png, .svg, .pdf; .gif for --sweep). Default: from FILE's name.")
@click.option("--fix", "fixes", multiple=True, metavar="NAME=VALUE",
              help="Draw the configuration with these joints fixed (file units); repeatable.")
@click.option("--sweep", "sweep_joint", metavar="NAME",
              help="Animate the mechanism driven through NAME's reachable set (GIF).")
@click.option("--frames", type=click.IntRange(min=2), default=48, show_default=True,
              help="Frames of a --sweep.")
@click.option("--at-limits", is_flag=True,
              help="Small multiples: a configuration at each end of every joint's range.")
@click.option("--debug", is_flag=True, help="Show tracebacks of errors.")
@budgeted
def draw(file: str, output: str | None, fixes: tuple[str, ...], sweep_joint: str | None,
         frames: int, at_limits: bool, debug: bool) -> None:
    """Draw a closing configuration of the mechanism in FILE (spherical loops on the unit sphere).

    \b
    Examples:
      linkage draw mechanisms/spherical-four-bar.yaml -o four-bar.png
      linkage draw mechanisms/spherical-four-bar.yaml --fix crank=40
      linkage draw mechanisms/spherical-four-bar.yaml --sweep crank
      linkage draw mechanisms/spherical-four-bar.yaml --at-limits

    Every drawn configuration closes every loop (residual < 1e-9).  Prints the path written.
    Exit code 0: drawn; 1: the mechanism cannot be assembled; 2: invalid file or usage;
    3: undecided (no verified configuration to draw, no proof that none exists).
    """
    from .show import report
    from .solving.solver import solve as solve_mechanism

    if sweep_joint and at_limits:
        raise click.UsageError("--sweep and --at-limits make different pictures: choose one")
    _check_output(output, (".gif", ".png") if sweep_joint else PICTURES,
                  "an animation (--sweep)" if sweep_joint else "a picture")
    try:
        mechanism = spec.load(file)
        fixed = _parse_fix(mechanism, fixes)
        names = [j.name for j in mechanism.joints]
        if sweep_joint and sweep_joint not in names:
            hint = spec.suggest(sweep_joint, names)
            raise click.BadParameter(f"no joint {sweep_joint!r} in {file}"
                                     + (f": {hint}" if hint else ""), param_hint="--sweep")
        solution = solve_mechanism(mechanism, fixed)
    except click.BadParameter:
        raise
    except LinkageError as exc:
        _fail(located(file, exc), debug)
    if solution.undecided:
        click.echo(f"{file}: undecided, nothing to draw: {solution.undecided}", err=True)
        sys.exit(3)
    if not solution.assembles:
        reason = report.blocked_message(solution, mechanism.units) if solution.blocked_by else ""
        click.echo(f"{file}: cannot be assembled, nothing to draw{': ' + reason if reason else ''}",
                   err=True)
        sys.exit(1)
    try:
        written = _picture(file, mechanism, solution, output, fixes, fixed, sweep_joint, frames,
                           at_limits)
    except Exception as exc:  # a drawing that fails is one clear line, never a traceback
        _fail(f"internal error while drawing {file}: {exc!r}", debug)
    click.echo(str(written))


def _picture(file: str, mechanism, solution, output, fixes, fixed, sweep_joint, frames: int,
             at_limits: bool) -> Path:
    """``draw``'s picture: a sweep, the ends of every range, or one configuration; the
    path written."""
    from .show import draw as pictures
    from .show import motion, report

    stem = Path(file).stem
    if sweep_joint:
        reachable = next(r.feasible for r in solution.joints if r.joint.name == sweep_joint)
        path = Path(output or f"{stem}-sweep-{sweep_joint}.gif")
        configurations = motion.sweep(mechanism, sweep_joint, solution.witness, reachable,
                                      frames, held=fixed)
        joint = mechanism.joint(sweep_joint)
        stops = motion.unreached_ends(mechanism, sweep_joint, solution.witness, reachable,
                                      configurations, frames)
        if stops is None:
            click.echo(f"{file}: {sweep_joint} cannot move: its value in this assembly is "
                       "isolated (one frame drawn)", err=True)
        for towards, reached, end in stops or ():
            click.echo(f"{file}: could not continue {sweep_joint} {towards} past "
                       f"{report.format_angle(reached, joint, mechanism.units)} (its set reaches "
                       f"{report.format_angle(end, joint, mechanism.units)}); "
                       f"{len(configurations)} frame(s) drawn", err=True)
        written = pictures.draw_sweep(mechanism, sweep_joint, configurations, path)
    elif at_limits:
        path = Path(output or f"{stem}-limits.png")
        written = pictures.draw_at_limits(mechanism, motion.at_limits(mechanism, solution), path,
                                          reached=bool(solution.reached_at))
    else:
        path = Path(output or f"{stem}.png")
        what = ("fixed " + ", ".join(fixes)) if fixes else "witness"
        written = pictures.draw_configuration(
            mechanism, solution.witness, path, f"{what}: residual {solution.residual:.1e}")
    return written


from .sweep.cli import plot_sweep, sweep  # noqa: E402  (after main: commands of its group)

main.add_command(sweep)
main.add_command(plot_sweep)
