"""Who solves the chunks of a sweep: a local pool of processes, or a Dask cluster.

A chunk is a list of variants solved one after the other in one process (the
modules imported once per worker, the file composed once per worker or Dask thread,
never per variant).  Both
engines hand each finished chunk to ``on_chunk(chunk, rows)`` as it arrives, and
neither lets a variant end the sweep:

- **local** (``run_local``): ``jobs`` worker processes, forked once from a parent that
  has imported the solver, each fed chunk after chunk and sending each row back as it
  is done.  Each variant runs under the work budget and the memory ceiling
  (``budget.limited``).  A worker that dies (the
  kernel's out-of-memory killer, a signal) costs the variant it was solving, which
  becomes a row with that error; the rest of its chunk goes back in the queue, and a
  new worker takes its place.
- **Dask** (``run_dask``): the chunks are tasks on an existing ``distributed``
  cluster; the scheduler retries a task whose worker was lost.  A chunk that fails
  anyway is split into tasks of one variant each, and a variant that fails alone is
  a row with the error.  Within a worker each variant runs under the work budget
  (a timer thread: tasks do not run on the main thread); the memory is the
  worker's own limit (``dask worker --memory-limit``).
"""

from __future__ import annotations

import multiprocessing
import os
import threading
from collections import deque
from collections.abc import Callable
from dataclasses import dataclass
from multiprocessing.connection import wait

from ..solving import forked
from .rows import solve_variant
from .variants import Template


@dataclass(frozen=True)
class Job:
    """Variants ``numbers`` (with their ``values``) of chunk ``chunk``."""

    chunk: int
    numbers: tuple[int, ...]
    values: tuple[tuple[float, ...], ...]


@dataclass(frozen=True)
class Work:
    """What every variant shares: the file's text and name, the paths varied, the
    budget per variant (seconds, memory bytes or None)."""

    text: str
    file: str
    paths: tuple[str, ...]
    seconds: float | None
    memory: int | None


class Collector:
    """Rows of chunks that may arrive in pieces; ``add`` returns the chunks completed."""

    def __init__(self, jobs: list[Job], on_chunk: Callable[[int, list[dict]], None]):
        self.wanted = {j.chunk: set(j.numbers) for j in jobs}
        self.rows: dict[int, dict[int, dict]] = {j.chunk: {} for j in jobs}
        self.on_chunk = on_chunk

    def add(self, chunk: int, rows: list[dict]) -> None:
        got = self.rows[chunk]
        for row in rows:
            got[row["variant"]] = row
        if set(got) >= self.wanted[chunk]:
            self.on_chunk(chunk, [got[n] for n in sorted(got)])


_templates = threading.local()


def _template(work: Work) -> Template:
    """The file composed once per worker thread (a template is rewritten per variant, so
    threads do not share one)."""
    cache = getattr(_templates, "by_work", None)
    if cache is None:
        cache = _templates.by_work = {}
    key = (work.text, work.file, work.paths)
    if key not in cache:
        cache.clear()
        cache[key] = Template(work.text, work.file, list(work.paths))
    return cache[key]


def solve_chunk(work: Work, numbers, values) -> list[dict]:
    """The rows of these variants, solved here one after the other (a Dask task)."""
    os.environ[forked.JOBS_VARIABLE] = "1"  # the chunks are what runs at once
    template = _template(work)
    return [solve_variant(template, n, v, work.seconds, work.memory)
            for n, v in zip(numbers, values)]


def died_row(work: Work, number: int, values, why: str) -> dict:
    """The row of a variant whose process died while solving it."""
    return {"variant": number, **dict(zip(work.paths, map(float, values))),
            "assembles": None, "mobility": None, "error": why}


def _worker(conn, template: Template, work: Work) -> None:
    """A local worker: solve the jobs the parent sends (None: stop), sending each row as
    it is done and None after each job."""
    os.environ[forked.JOBS_VARIABLE] = "1"
    try:
        while (job := conn.recv()) is not None:
            for n, v in zip(job.numbers, job.values):
                conn.send(solve_variant(template, n, v, work.seconds, work.memory))
            conn.send(None)
    except (EOFError, OSError):  # the parent is gone
        pass
    finally:
        conn.close()


def _death(exitcode: int | None) -> str:
    if exitcode is not None and exitcode < 0:
        return (f"the solving process was killed by signal {-exitcode}" +
                (" (out of memory?)" if -exitcode == 9 else ""))
    return f"the solving process ended with exit code {exitcode}"


def run_local(jobs: list[Job], work: Work, processes: int,
              on_chunk: Callable[[int, list[dict]], None]) -> None:
    """Solve every job on up to ``processes`` worker processes, each forked once and fed
    job after job (a worker lost is replaced)."""
    from ..solving import solver  # noqa: F401  (imported once, before the forks)

    context = multiprocessing.get_context("fork")
    template = Template(work.text, work.file, list(work.paths))
    collector = Collector(jobs, on_chunk)
    pending = deque(jobs)
    idle: list = []
    busy: dict = {}  # connection -> (process, job, numbers received)

    def start():
        mine, theirs = context.Pipe()
        process = context.Process(target=_worker, args=(theirs, template, work), daemon=True)
        process.start()
        theirs.close()
        return mine, process

    workers = dict(start() for _ in range(min(processes, len(jobs))))
    idle.extend(workers)
    try:
        while pending or busy:
            while pending and idle:
                conn = idle.pop()
                job = pending.popleft()
                conn.send(job)
                busy[conn] = (workers[conn], job, [])
            for conn in wait(list(busy)):
                process, job, received = busy[conn]
                try:
                    row = conn.recv()
                except (EOFError, OSError):
                    del busy[conn], workers[conn]
                    conn.close()
                    process.join()
                    _after_death(job, received, process.exitcode, work, collector, pending)
                    fresh, replacement = start()
                    workers[fresh] = replacement
                    idle.append(fresh)
                    continue
                if row is None:  # the job is done
                    del busy[conn]
                    idle.append(conn)
                    continue
                received.append(row["variant"])
                collector.add(job.chunk, [row])
        for conn in workers:
            conn.send(None)
    finally:
        forked.stop(workers)


def _after_death(job: Job, received: list[int], exitcode, work: Work,
                 collector: Collector, pending: deque) -> None:
    """A child ended: the variant it was on (if any) is a row with why; the rest of its
    chunk goes back in the queue."""
    left = [(n, v) for n, v in zip(job.numbers, job.values) if n not in set(received)]
    if not left:
        return
    (number, values), rest = left[0], left[1:]
    collector.add(job.chunk, [died_row(work, number, values, _death(exitcode))])
    if rest:
        pending.appendleft(Job(job.chunk, tuple(n for n, _ in rest), tuple(v for _, v in rest)))


#: seconds to reach a Dask scheduler before giving up (an OSError)
CONNECT_SECONDS = 10.0


def run_dask(address: str, jobs: list[Job], work: Work,
             on_chunk: Callable[[int, list[dict]], None]) -> None:
    """Solve every job as a task on the Dask cluster whose scheduler is at ``address``."""
    from distributed import Client, as_completed

    collector = Collector(jobs, on_chunk)
    with Client(address, timeout=CONNECT_SECONDS) as client:
        futures = {}
        for job in jobs:
            future = client.submit(solve_chunk, work, job.numbers, job.values, pure=False)
            futures[future] = job
        finished = as_completed(list(futures))
        for future in finished:
            job = futures.pop(future)
            if future.status == "finished":
                collector.add(job.chunk, future.result())
                continue
            why = f"the Dask task failed: {type(future.exception()).__name__}: " \
                  f"{future.exception()}"
            if len(job.numbers) == 1:
                collector.add(job.chunk, [died_row(work, job.numbers[0], job.values[0], why)])
                continue
            for n, v in zip(job.numbers, job.values):
                single = Job(job.chunk, (n,), (v,))
                retry = client.submit(solve_chunk, work, single.numbers, single.values,
                                      pure=False)
                futures[retry] = single
                finished.add(retry)
