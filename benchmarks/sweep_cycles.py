"""Random sweep of cyclic mechanisms against least squares (a bug hunt, not a timing).

Three families, drawn at random with random joint limits: ``spherical`` (two
spherical loops sharing a and b, as mechanisms/two-loops-sharing-two-joints.yaml),
``planar`` (Stephenson six-bars sharing o2 and b, as
mechanisms/planar-stephenson-six-bar.yaml) and ``spatial`` (7R loops with offsets
along six axes, triangulated into a cycle of three equations, as
mechanisms/spatial-six-bar.yaml).  For each one:

- MISSED: least squares (the tests' oracle, 3 random starts) closes the loops at a
  value outside the solver's enclosure, or the solver says it cannot be assembled;
- UNREACHED: an arc of an enclosure holds no verified value (allowed, and named in
  the report, but each is worth a look: two such findings became tests in
  tests/test_reach.py);
- and for every set flagged exact (a cycle that fixing the cut leaves rigid):
  END: SLSQP, maximising or minimising the joint under closure from the reported
  end's configuration (``tests.oracles.mechanism.extremum``), closes at a value
  more than 1e-8 outside the set; HOLE: least squares (6 starts) closes with the
  joint fixed in the middle of a gap between two arcs, within its limits; FILLED:
  it closes nothing from 60 starts with the joint fixed in the middle of an arc (so
  the oracle's arcs differ in number from the solver's).

Run:  python benchmarks/sweep_cycles.py spherical 1 200
      (family, seed, count; about 2-4 s per mechanism that assembles)
"""

from __future__ import annotations

import os
import random
import sys
from pathlib import Path

import numpy as np

os.environ.setdefault("LINKAGE_JOBS", "1")
sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from linkage_cli.geometry.arcs import TAU  # noqa: E402
from linkage_cli.mechanism import spec  # noqa: E402
from linkage_cli.solving.solver import solve  # noqa: E402
from tests.oracles.mechanism import extremum, solutions  # noqa: E402


def _limits(rng: random.Random, names: str | list[str], share: float) -> dict[str, str]:
    out = {}
    for q in names:
        if rng.random() < share:
            lo = rng.uniform(0, 360)
            out[q] = f"{{limits: [{lo!r}, {lo + rng.uniform(20, 220)!r}]}}"
    return out


def spherical(rng: random.Random) -> str:
    twists = [rng.uniform(10, 120) for _ in range(9)]
    limits = _limits(rng, "abcdefg", 0.4)
    first = ", ".join(f"{{joint: {q}, twist: {t!r}}}" for q, t in zip("abcd", twists[:4]))
    second = ", ".join(f"{{joint: {q}, twist: {t!r}}}" for q, t in zip("abefg", twists[4:]))
    joints = ", ".join(f"{q}: {limits.get(q, '{}')}" for q in "abcdefg")
    return (f"name: random two spherical loops\nunits: deg\njoints: {{{joints}}}\nloops:\n"
            f"  - name: one\n    links: [{first}]\n  - name: two\n    links: [{second}]\n")


def planar(rng: random.Random) -> str:
    names = ["o1", "a", "b", "o2", "c", "d", "o4"]
    lengths = [rng.uniform(0.8, 3.5) for _ in range(9)]
    bend_o2, bend_b = rng.uniform(0, 360), rng.uniform(0, 360)
    limits = _limits(rng, names, 0.3)
    joints = ", ".join(f"{q}: {limits.get(q, '{}')}" for q in names)
    four = ", ".join(f"{{joint: {q}, length: {v!r}}}" for q, v in zip(["o1", "a", "b", "o2"], lengths))
    five = (f"{{joint: -o2, angle: {bend_o2!r}, length: {lengths[4]!r}}}, "
            f"{{joint: -b, angle: {bend_b!r}, length: {lengths[5]!r}}}, "
            + ", ".join(f"{{joint: {q}, length: {v!r}}}" for q, v in zip(["c", "d", "o4"], lengths[6:])))
    return (f"name: random Stephenson six-bar\nunits: deg\njoints: {{{joints}}}\nloops:\n"
            f"  - name: four-bar\n    links: [{four}]\n  - name: five-bar\n    links: [{five}]\n")


def spatial(rng: random.Random) -> str:
    """A 7R loop with offsets along six axes, as the paper's six-bar
    (mechanisms/spatial-six-bar.yaml): triangulated into three equations in a cycle."""
    names = [f"t{k}" for k in range(1, 8)]
    limits = _limits(rng, names, 0.25)
    joints = ", ".join(f"{q}: {limits.get(q, '{}')}" for q in names)
    links = [f"{{joint: {q}, offset: {rng.uniform(0.3, 1.5)!r}, twist: {rng.uniform(20, 160)!r}}}"
             for q in names[:6]] + [f"{{joint: t7, twist: {rng.uniform(20, 160)!r}}}"]
    return (f"name: random spatial six-bar\nunits: deg\njoints: {{{joints}}}\nloops:\n"
            f"  - name: main\n    links: [{', '.join(links)}]\n")


def check(text: str, seed: int) -> list[str]:
    """What is wrong with the solve of one mechanism (empty: nothing)."""
    mech = spec.loads(text)
    solution = solve(mech)
    found = solutions(mech, np.random.default_rng(seed), starts=3)
    if not solution.assembles:
        return ["MISSED: least squares assembles it"] if found else []
    sets = {r.joint.name: r.feasible for r in solution.joints} | dict(solution.auxiliary)
    problems = [f"MISSED: {q} = {v!r} closes, outside {sets[q]}"
                for config in found for q, v in config.items()
                if q in sets and not sets[q].contains(v, 1e-7)]
    for q, ends in (solution.reached or {}).items():
        problems += [f"UNREACHED: {q} arc {arc}" for arc, e in zip(sets[q], ends) if e is None]
    rng = np.random.default_rng(seed)
    for r in solution.joints:
        if r.exact and not solution.cyclic:
            problems += _exact_problems(mech, solution, r, rng)
    return problems


#: how far past an exact end the oracle may get (SLSQP's own precision is ~1e-10)
END_AGREEMENT = 1e-8


def _exact_problems(mech, solution, result, rng) -> list[str]:
    """What the oracles find wrong with one exact set (the module docstring)."""
    q, s = result.joint.name, result.feasible
    if s.is_full() or s.is_empty():
        return []
    out = []
    limits = result.joint.limits.endpoints()
    for (lo, hi), pair in zip(s.arcs, solution.reached_at[q]):
        for end, config, sign in ((lo, pair[0], 1.0), (hi, pair[1], -1.0)):
            if any(abs((end - e + np.pi) % TAU - np.pi) < 1e-9 for e in limits):
                continue
            found, closes = extremum(mech, config, q, sign)
            if closes < 1e-9 and not s.contains(found, END_AGREEMENT):
                out.append(f"END: {q} closes at {found!r}, beyond the end {end!r} of {s}")
    arcs = list(s.arcs)
    for (_, a), (b, _) in zip(arcs, arcs[1:] + [(arcs[0][0] + TAU, 0.0)]):
        middle = 0.5 * (a + b) if b > a else None
        if (middle is not None and result.joint.limits.contains(middle)
                and solutions(mech, rng, starts=6, fixed={q: middle})):
            out.append(f"HOLE: {q} = {middle!r} closes, in a gap of {s}")
    for lo, hi in arcs:  # least squares misses thin families from few starts: up to 60
        middle = 0.5 * (lo + hi)
        if hi - lo > 1e-6 and not any(solutions(mech, rng, starts=starts, fixed={q: middle})
                                      for starts in (6, 54)):
            out.append(f"FILLED: {q} = {middle!r} closes nothing, inside {s}")
    return out


def main() -> None:
    family, seed, count = sys.argv[1], int(sys.argv[2]), int(sys.argv[3])
    draw = {"spherical": spherical, "planar": planar, "spatial": spatial}[family]
    rng = random.Random(seed)
    bad = 0
    for trial in range(count):
        text = draw(rng)
        problems = check(text, trial)
        if problems:
            bad += 1
            print(f"--- trial {trial}:", *problems, sep="\n  ")
            print(text, flush=True)
    print(f"{family}, seed {seed}: {count} mechanisms, {bad} with findings")


if __name__ == "__main__":
    main()
