"""The work budget of a command: seconds and a memory ceiling, and the stage that spent it.

``limited(seconds, memory)`` runs a block under both: the address space is capped
with ``resource.setrlimit(RLIMIT_AS)`` (an allocation past it raises MemoryError in
this process and in the helpers it forks, long before the kernel would kill
anything), and when the seconds are up ``BudgetSpent`` is raised in the thread that
runs the block: by ``signal.setitimer`` in the main thread, by a watchdog thread
(``PyThreadState_SetAsyncExc``, delivered at the block's next Python instruction)
in any other (a Dask worker's).  Both become one ``BudgetSpent``, whose message
names the stage the solve was in (``stage``: "propagating loop 'L' (line 7): 20
joints, 20 limited"), so that the command stops cleanly with exit 3 (undecided).

``stage(text)`` is cheap (an attribute of the thread's budget): the solver calls it
as it enters each stage; a progress display (``progress``) shows it on a terminal.
"""

from __future__ import annotations

import contextlib
import ctypes
import os
import resource
import signal
import threading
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


class _Work:
    """The stage a thread's work is in, and when its budget started."""

    def __init__(self) -> None:
        self.stage = "starting"
        self.started = time.perf_counter()


_local = threading.local()


def _work() -> _Work:
    work = getattr(_local, "work", None)
    if work is None:
        work = _local.work = _Work()
    return work


def stage(text: str) -> None:
    """Record the stage the work is in (for the budget's message and the progress)."""
    _work().stage = text


def current() -> tuple[str, float]:
    """The current stage of this thread's work and the seconds since its budget started."""
    work = _work()
    return work.stage, time.perf_counter() - work.started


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
    limit); raise ``BudgetSpent`` naming the stage when either runs out.  The memory
    ceiling is the whole process's: give it only where one block runs at a time."""
    work = _local.work = _Work()
    old_limit = resource.getrlimit(resource.RLIMIT_AS)
    if memory is not None:
        hard = old_limit[1]
        cap = memory if hard == resource.RLIM_INFINITY else min(memory, hard)
        resource.setrlimit(resource.RLIMIT_AS, (cap, hard))

    def spent() -> BudgetSpent:
        return BudgetSpent(f"the work budget of {seconds:g} s was spent while {work.stage}")

    try:
        with _alarm(seconds, spent):
            yield
    except MemoryError:
        raise BudgetSpent(f"the memory ceiling of {_gigabytes(memory or 0)} was reached while "
                          f"{work.stage}") from None
    finally:
        if memory is not None:
            resource.setrlimit(resource.RLIMIT_AS, old_limit)


@contextlib.contextmanager
def _alarm(seconds: float | None, spent):
    """Raise ``spent()`` in this thread after ``seconds`` (None: never)."""
    if seconds is None:
        yield
        return
    if threading.current_thread() is threading.main_thread() and hasattr(signal, "setitimer"):
        def out_of_time(signum, frame):
            raise spent()

        old_handler = signal.signal(signal.SIGALRM, out_of_time)
        signal.setitimer(signal.ITIMER_REAL, seconds)
        try:
            yield
        finally:
            signal.setitimer(signal.ITIMER_REAL, 0)
            signal.signal(signal.SIGALRM, old_handler)
        return
    with _timer_thread(seconds, spent):
        yield


class _Watchdog:
    """One thread per process that raises ``BudgetSpent`` in threads whose deadline has
    passed (``PyThreadState_SetAsyncExc``): a thread per budget would cost a sweep's
    variants a thread start each."""

    def __init__(self) -> None:
        self.lock = threading.Condition()
        self.deadlines: dict[int, float] = {}  # thread ident -> deadline (perf_counter)
        self.fired: set[int] = set()
        self.thread: threading.Thread | None = None

    def arm(self, ident: int, seconds: float) -> None:
        with self.lock:
            self.deadlines[ident] = time.perf_counter() + seconds
            if self.thread is None or not self.thread.is_alive():
                self.thread = threading.Thread(target=self._watch, daemon=True,
                                               name="linkage-budget")
                self.thread.start()
            self.lock.notify()

    def disarm(self, ident: int) -> None:
        """Forget the deadline; an exception set just as the block ended is withdrawn, so
        none escapes into the code after it."""
        with self.lock:
            self.deadlines.pop(ident, None)
            if ident in self.fired:
                self.fired.discard(ident)
                ctypes.pythonapi.PyThreadState_SetAsyncExc(ctypes.c_ulong(ident), None)

    def _watch(self) -> None:
        with self.lock:
            while True:
                now = time.perf_counter()
                for ident, deadline in list(self.deadlines.items()):
                    if deadline <= now:
                        del self.deadlines[ident]
                        self.fired.add(ident)
                        ctypes.pythonapi.PyThreadState_SetAsyncExc(
                            ctypes.c_ulong(ident), ctypes.py_object(BudgetSpent))
                soonest = min(self.deadlines.values(), default=None)
                self.lock.wait(None if soonest is None else max(soonest - now, 0.0))


_watchdog = _Watchdog()


@contextlib.contextmanager
def _timer_thread(seconds: float, spent):
    """Off the main thread (no signals there): the watchdog sets ``BudgetSpent`` as this
    thread's asynchronous exception; the class is raised, and turned into ``spent()``
    (with its message) here."""
    ident = threading.get_ident()
    _watchdog.arm(ident, seconds)
    try:
        yield
    except BudgetSpent as exc:
        if exc.args:
            raise
        raise spent() from None
    finally:
        _watchdog.disarm(ident)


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
    work = _work()
    done = threading.Event()

    def show() -> None:
        if done.wait(PROGRESS_AFTER):
            return
        with console.status("") as status:
            while not done.wait(0.2):
                status.update(f"{work.stage} ({time.perf_counter() - work.started:.0f} s)")

    thread = threading.Thread(target=show, daemon=True)
    thread.start()
    try:
        yield
    finally:
        done.set()
        thread.join()
