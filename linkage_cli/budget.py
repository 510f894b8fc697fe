"""The work budget of a command: seconds and a memory ceiling, and the stage that spent it.

``limited(seconds, memory)`` runs a block under both: the address space is capped
with ``resource.setrlimit(RLIMIT_AS)`` (an allocation past it raises MemoryError in
this process and in the helpers it forks, long before the kernel would kill
anything), and ``signal.setitimer`` raises ``BudgetSpent`` in the main thread when
the seconds are up.  Both become one ``BudgetSpent``, whose message names the stage
the solve was in (``stage``: "propagating loop 'L' (line 7): 20 joints, 20
limited"), so that the command stops cleanly with exit 3 (undecided).

``stage(text)`` is cheap (a module variable): the solver calls it as it enters each
stage; a progress display (``progress``) shows it on a terminal.
"""

from __future__ import annotations

import contextlib
import os
import resource
import signal
import time

#: the default budget of a command (seconds)
DEFAULT_SECONDS = 60.0
#: the default memory ceiling: this fraction of the machine's memory (or of the
#: control group's limit, where lower)
MEMORY_FRACTION = 0.5


class BudgetSpent(BaseException):
    """The work budget (seconds or memory) was spent before an answer: undecided.  Not
    an ``Exception``: no handler of errors (an invalid file, an internal error) takes it
    for one of theirs, as none takes KeyboardInterrupt."""


_stage = "starting"
_started = 0.0


def stage(text: str) -> None:
    """Record the stage the work is in (for the budget's message and the progress)."""
    global _stage
    _stage = text


def current() -> tuple[str, float]:
    """The current stage and the seconds since the budget started."""
    return _stage, time.perf_counter() - _started


def machine_memory() -> int:
    """The memory this process may use, in bytes: the machine's, or its control
    group's limit where that is lower."""
    total = os.sysconf("SC_PAGE_SIZE") * os.sysconf("SC_PHYS_PAGES")
    try:
        with open("/sys/fs/cgroup/memory.max") as f:
            text = f.read().strip()
        if text.isdigit():
            total = min(total, int(text))
    except OSError:
        pass
    return total


def default_memory() -> int:
    """The default memory ceiling (bytes): MEMORY_FRACTION of ``machine_memory``."""
    return int(MEMORY_FRACTION * machine_memory())


def _gigabytes(n: int) -> str:
    return f"{n / 2**30:.3g} GB"


@contextlib.contextmanager
def limited(seconds: float | None = DEFAULT_SECONDS, memory: int | None = None):
    """Run the block within ``seconds`` and ``memory`` bytes of address space (None: no
    limit); raise ``BudgetSpent`` naming the stage when either runs out."""
    global _started
    _started = time.perf_counter()
    stage("starting")
    old_limit = resource.getrlimit(resource.RLIMIT_AS)
    if memory is not None:
        hard = old_limit[1]
        cap = memory if hard == resource.RLIM_INFINITY else min(memory, hard)
        resource.setrlimit(resource.RLIMIT_AS, (cap, hard))

    def out_of_time(signum, frame):
        raise BudgetSpent(f"the work budget of {seconds:g} s was spent while {_stage}")

    timed = seconds is not None and hasattr(signal, "setitimer")
    old_handler = signal.signal(signal.SIGALRM, out_of_time) if timed else None
    if timed:
        signal.setitimer(signal.ITIMER_REAL, seconds)
    try:
        yield
    except MemoryError:
        raise BudgetSpent(f"the memory ceiling of {_gigabytes(memory or 0)} was reached while "
                          f"{_stage}") from None
    finally:
        if timed:
            signal.setitimer(signal.ITIMER_REAL, 0)
            signal.signal(signal.SIGALRM, old_handler)
        if memory is not None:
            resource.setrlimit(resource.RLIMIT_AS, old_limit)


#: a solve shorter than this shows no progress
PROGRESS_AFTER = 1.0


@contextlib.contextmanager
def progress(console):
    """On a terminal (``console.is_terminal``), after PROGRESS_AFTER seconds, a status line
    on ``console`` with the stage and the seconds spent, until the block ends; nothing
    when it is not a terminal."""
    if not console.is_terminal:
        yield
        return
    import threading

    done = threading.Event()

    def show() -> None:
        if done.wait(PROGRESS_AFTER):
            return
        with console.status("") as status:
            while not done.wait(0.2):
                text, seconds = current()
                status.update(f"{text} ({seconds:.0f} s)")

    thread = threading.Thread(target=show, daemon=True)
    thread.start()
    try:
        yield
    finally:
        done.set()
        thread.join()
