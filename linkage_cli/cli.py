"""The ``linkage`` command line: thin click commands that call the library and report.

Exit codes: 0 the answer is yes, 1 the answer is no, 2 the command could not do its job.
"""

from __future__ import annotations

import difflib
import json
import math
import sys
import traceback

import click
from rich.console import Console

from . import report, spec
from .errors import LinkageError
from .expressions import ExpressionError, evaluate

out = Console(highlight=False)


def _fail(message: str, debug: bool) -> None:
    """One unwrapped line on stderr (editors and CI read ``file ... line``), exit 2."""
    if debug:
        click.echo(traceback.format_exc(), err=True)
    click.echo(f"error: {message}", err=True)
    sys.exit(2)


def _parse_fix(mechanism, items: tuple[str, ...]) -> dict[str, float]:
    fixed = {}
    names = [j.name for j in mechanism.joints]
    for item in items:
        name, sep, text = item.partition("=")
        name = name.strip()
        if not sep:
            raise click.BadParameter(f"expected NAME=VALUE, got {item!r}", param_hint="--fix")
        if name not in names:
            close = difflib.get_close_matches(name, names, n=1)
            hint = f": did you mean {close[0]!r}?" if close else ""
            raise click.BadParameter(f"no joint {name!r} in {mechanism.file}{hint}",
                                     param_hint="--fix")
        try:
            value = evaluate(text)
        except ExpressionError as exc:
            raise click.BadParameter(f"{item!r}: {exc}", param_hint="--fix") from None
        joint = mechanism.joint(name)
        if joint.revolute and mechanism.units == "deg":
            value = math.radians(value)
        fixed[name] = value
    return fixed


@click.group(context_settings={"help_option_names": ["-h", "--help"]})
@click.version_option(package_name="linkage-cli")
def main() -> None:
    """Exact assembly solver for closed kinematic chains with limited-range joints.

    \b
    Example:
      linkage solve mechanisms/spherical-four-bar.yaml
    """


@main.command()
@click.argument("file", type=click.Path(dir_okay=False))
@click.option("--json", "as_json", is_flag=True, help="Print the JSON document instead of the table.")
@click.option("--units", type=click.Choice(["deg", "rad"]), help="Units of the table (default: the file's).")
@click.option("--fix", "fixes", multiple=True, metavar="NAME=VALUE",
              help="Fix a joint at a value (file units); repeatable.")
@click.option("--precision", type=float, default=1e-9, show_default=True,
              help="Target precision (radians) of sets found by iteration.")
@click.option("--debug", is_flag=True, help="Show tracebacks of errors.")
def solve(file: str, as_json: bool, units: str | None, fixes: tuple[str, ...], precision: float,
          debug: bool) -> None:
    """Reachable set of every joint of the mechanism in FILE, and a closing configuration.

    \b
    Examples:
      linkage solve mechanisms/spherical-four-bar.yaml
      linkage solve mechanisms/fig4-equation.yaml --units rad --json
      linkage solve mechanisms/spherical-four-bar.yaml --fix crank=40

    Exit code 0: it assembles; 1: it cannot be assembled; 2: invalid file or usage.
    """
    from .solver import solve as solve_mechanism

    try:
        mechanism = spec.load(file)
        for warning in mechanism.warnings:
            click.echo(f"warning: {warning}", err=True)
        fixed = _parse_fix(mechanism, fixes)
        solution = solve_mechanism(mechanism, fixed, precision)
    except click.BadParameter:
        raise
    except LinkageError as exc:
        _fail(str(exc), debug)
    except Exception as exc:  # an internal error still gets one clear line
        _fail(f"internal error while solving {file}: {exc!r}", debug)
    shown_units = units or mechanism.units
    if as_json:
        click.echo(json.dumps(report.solution_json(solution), indent=2))
        if solution.blocked_by is not None:
            click.echo(report.blocked_message(solution, shown_units), err=True)
    else:
        out.print(report.solution_table(solution, shown_units))
    sys.exit(0 if solution.assembles else 1)

