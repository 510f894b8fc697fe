"""Run work at once in a second process: a child made by ``os.fork``.

``halves(work, items)`` returns ``work(items)`` computed as
``work(first half) + work(second half)``, the second half in the child;
``meanwhile(work)`` computes ``work()`` in the child while the parent goes on
with something else, and hands it over when asked for.  The child inherits
everything the parent computed, caches included; its result comes back
pickled through a pipe.  When fork is unavailable (not POSIX), when the
process may use one CPU only, when the items are too few to pay for a fork (a
few ms), when ``LINKAGE_JOBS=1`` is set (``linkage check``'s workers set it:
there the files are what runs at once), when a child runs already, or when
the child fails in any way, the parent computes the work itself: the result
never depends on how it was made.  On Linux the child is killed when the
parent dies (a CI timeout, ``kill -9``): no orphan computes on; and a child
whose result came back is waited for at exit, so none outlives the command.
"""

from __future__ import annotations

import atexit
import os
import pickle
import signal
import sys
from collections.abc import Callable, Iterator, Sequence
from contextlib import contextmanager
from typing import TypeVar

T = TypeVar("T")
R = TypeVar("R")

#: fewest items worth a fork
MIN_ITEMS = 8
#: set to 1 for one process only
JOBS_VARIABLE = "LINKAGE_JOBS"
#: bytes a pipe from a child may hold (Linux's default cap of pipe sizes)
PIPE_BYTES = 1 << 20
#: children whose result came back, not reaped yet (``_reap_finished``)
_finishing: list[int] = []
#: whether this process has a child computing, or is one: work asked for meanwhile
#: runs here, so at most two processes run
_busy = False


def _forking() -> bool:
    """Whether a second process may run: fork exists, more than one CPU is ours and
    ``LINKAGE_JOBS`` is not 1."""
    if not hasattr(os, "fork") or os.environ.get(JOBS_VARIABLE, "").strip() == "1":
        return False
    cpus = len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else os.cpu_count()
    return (cpus or 1) > 1


def _die_with(parent: int) -> None:
    """In the child: be killed when the parent dies (Linux's PR_SET_PDEATHSIG), and
    leave at once if it died already; elsewhere the child ends with its half."""
    if sys.platform.startswith("linux"):
        import ctypes

        try:
            ctypes.CDLL(None).prctl(1, signal.SIGKILL)  # 1: PR_SET_PDEATHSIG
        except (OSError, AttributeError):
            pass
    if os.getppid() != parent:
        os._exit(1)


def _start(work: Callable[[], object]) -> tuple[int, int] | None:
    """Fork a child that computes ``work()`` and sends it pickled: the child's pid and
    the pipe's read end; None where no second process may run (or one runs already)."""
    global _busy
    if _busy or not _forking():
        return None
    _reap_finished()
    read_end, write_end = os.pipe()
    _widen_pipe(write_end)
    parent = os.getpid()
    pid = os.fork()
    if pid == 0:  # the child: compute, send, and leave without any clean-up of the parent's
        status = 1
        _busy = True
        try:
            _die_with(parent)
            os.close(read_end)
            with os.fdopen(write_end, "wb") as out:
                pickle.dump(work(), out, protocol=pickle.HIGHEST_PROTOCOL)
            status = 0
        finally:
            os._exit(status)
    os.close(write_end)
    _busy = True
    return pid, read_end


def _collect(child: tuple[int, int]) -> tuple[bool, object]:
    """Wait for the child of ``_start``: (True, its result), or (False, None) when it
    failed.  Ends the parent's busy state.  A whole pickle read to the pipe's end is the
    child's result (a child that failed sent none, or a cut one); the child is reaped
    later (``_reap_finished``), not waited for while it tears its memory down."""
    global _busy
    pid, read_end = child
    try:
        with os.fdopen(read_end, "rb") as inp:
            data = inp.read()
        try:
            result = pickle.loads(data)
        except Exception:
            os.waitpid(pid, 0)
            return False, None
        _finishing.append(pid)
        return True, result
    finally:
        _busy = False


def _reap_finished(block: bool = False) -> None:
    """Reap the children of ``_collect`` that have ended since (all of them, waiting,
    when ``block``: at exit, so that no child outlives the command)."""
    for pid in list(_finishing):
        try:
            done, _ = os.waitpid(pid, 0 if block else os.WNOHANG)
        except ChildProcessError:
            done = pid
        if done:
            _finishing.remove(pid)


atexit.register(_reap_finished, block=True)


def _widen_pipe(fd: int) -> None:
    """Let the pipe hold a whole result (Linux's F_SETPIPE_SZ, up to its cap): the
    child then writes it at once, instead of a pipeful each time the parent reads."""
    try:
        import fcntl

        fcntl.fcntl(fd, fcntl.F_SETPIPE_SZ, PIPE_BYTES)
    except (ImportError, AttributeError, OSError):
        pass


def _abandon(child: tuple[int, int]) -> None:
    """Kill the child of ``_start`` and reap it; end the parent's busy state."""
    global _busy
    pid, read_end = child
    os.close(read_end)
    os.kill(pid, signal.SIGKILL)
    os.waitpid(pid, 0)
    _busy = False


def halves(work: Callable[[Sequence[T]], list[R]], items: Sequence[T],
           least: int = MIN_ITEMS) -> list[R]:
    """``work(items)``, as ``work`` of the first half followed by ``work`` of the second
    (``work`` must give one result per item, and each half must be computable alone);
    in one process when there are fewer than ``least`` items (a fork costs a few ms)."""
    if len(items) < max(2, least):
        return work(items)
    middle = len(items) // 2
    first, second = items[:middle], items[middle:]
    child = _start(lambda: work(second))
    if child is None:
        return work(items)
    try:
        head = work(first)
    except BaseException:
        _abandon(child)
        raise
    made, tail = _collect(child)
    if not made or not isinstance(tail, list) or len(tail) != len(second):
        tail = work(second)
    return head + tail


@contextmanager
def meanwhile(work: Callable[[], R]) -> Iterator[Callable[[], R]]:
    """``work()`` computed in a child while the ``with`` block runs: the block gets a
    function that returns it (waiting for the child; computing it here, once, where
    there is no child or it failed).  While the child runs, ``halves`` inside the block
    computes in this process (at most two processes); a child whose result was not
    asked for is killed when the block is left."""
    child = _start(work)
    result: list[R] = []

    def get() -> R:
        nonlocal child
        if not result:
            made, value = _collect(child) if child is not None else (False, None)
            child = None
            result.append(value if made else work())
        return result[0]

    try:
        yield get
    finally:
        if child is not None:
            _abandon(child)


def stop(workers) -> None:
    """End worker processes (``{connection: process}``) that were told to stop: each is
    given a second to leave, then killed; their connections are closed."""
    for conn, process in workers.items():
        process.join(timeout=1)
        if process.is_alive():
            process.kill()
            process.join()
        conn.close()
