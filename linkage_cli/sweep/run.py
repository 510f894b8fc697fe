"""A whole sweep: plan the variants, solve the chunks not done yet, write the tables."""

from __future__ import annotations

import math
import time
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..mechanism import spec
from .engines import Job, Work, run_dask, run_local
from .store import Store, digest
from .variants import Parameter, Template, grid_values, latin_hypercube

#: at most this many variants in a chunk (one process solves a chunk in a row)
MAX_CHUNK = 250
#: the automatic chunk size aims at this many chunks (progress, resumption, balance)
CHUNKS_WANTED = 100


@dataclass
class Plan:
    """The variants of a sweep and the folder that keeps them."""

    work: Work
    parameters: list[Parameter]
    values: np.ndarray  # one row a variant, file units
    chunk: int
    store: Store

    @property
    def jobs(self) -> list[Job]:
        out = []
        for start in range(0, len(self.values), self.chunk):
            numbers = tuple(range(start, min(start + self.chunk, len(self.values))))
            out.append(Job(start // self.chunk, numbers,
                           tuple(tuple(map(float, self.values[n])) for n in numbers)))
        return out


def plan(file: str, parameters: list[Parameter], out: str | Path, samples: int | None = None,
         seed: int = 0, chunk: int | None = None, seconds: float | None = 60.0,
         memory: int | None = None) -> Plan:
    """Read FILE (an invalid file is a ``MechanismFileError``), check the paths (a
    ``UsageError`` names one that is not a number of the file) and lay out the variants:
    the grid of the parameters, or ``samples`` drawn by Latin hypercube from ``seed``."""
    mechanism = spec.load(file)
    text = Path(file).read_text(encoding="utf-8")
    paths = [p.path for p in parameters]
    Template(text, file, paths)  # every path names a number of the file
    values = latin_hypercube(parameters, samples, seed) if samples else grid_values(parameters)
    size = chunk or max(1, min(MAX_CHUNK, math.ceil(len(values) / CHUNKS_WANTED)))
    manifest = {
        "file": str(file), "name": mechanism.name, "sha256": digest(text),
        "parameters": [{"path": p.path, "low": p.low, "high": p.high, "count": p.count}
                       for p in parameters],
        "samples": samples, "seed": seed if samples else None, "variants": len(values),
        "chunk": size, "budget_seconds": seconds,
        "units": mechanism.units,
        "joints": [j.name for j in mechanism.joints],
        "joint_types": {j.name: j.type for j in mechanism.joints},
    }
    work = Work(text, str(file), tuple(paths), seconds, memory)
    return Plan(work, parameters, values, size, Store(out, manifest))


def run(the_plan: Plan, processes: int = 1, scheduler: str | None = None,
        on_progress: Callable[[int], None] | None = None,
        on_chunk: Callable[[int], None] | None = None):
    """Solve the chunks not on disk yet, each saved as it finishes; then the results
    table of every variant (pyarrow), written to DIR/results.parquet and .csv.
    ``on_progress(n)`` hears of n more variants done; ``on_chunk(chunk)`` of each chunk
    saved.  Returns (table, variants solved now, seconds)."""
    store = the_plan.store
    store.open()
    done = store.done()
    todo = [j for j in the_plan.jobs if j.chunk not in done]
    start = time.perf_counter()

    def finished(chunk: int, rows: list[dict]) -> None:
        store.write_chunk(chunk, rows)
        if on_progress:
            on_progress(len(rows))
        if on_chunk:
            on_chunk(chunk)

    if todo:
        if scheduler:
            run_dask(scheduler, todo, the_plan.work, finished)
        else:
            run_local(todo, the_plan.work, processes, finished)
    table = store.results()
    store.write_results(table)
    return table, sum(len(j.numbers) for j in todo), time.perf_counter() - start
