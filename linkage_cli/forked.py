"""Run two halves of a job at once: the second in a forked child process.

``halves(work, items)`` returns ``work(items)`` computed as
``work(first half) + work(second half)``, the second half in a child made by
``os.fork`` (it inherits everything the parent computed, caches included),
its result sent back pickled through a pipe.  When fork is unavailable (not
POSIX), when the process may use one CPU only, when the items are too few to
pay for a fork (a few ms), when ``LINKAGE_JOBS=1`` is set (``linkage check``'s
workers set it: there the files are what runs at once), or when the child
fails in any way, the parent computes the second half itself: the result
never depends on how it was made.  On Linux the child is killed when the
parent dies (a CI timeout, ``kill -9``): no orphan computes on.
"""

from __future__ import annotations

import os
import pickle
import signal
import sys
from collections.abc import Callable, Sequence
from typing import TypeVar

T = TypeVar("T")
R = TypeVar("R")

#: fewest items worth a fork
MIN_ITEMS = 8
#: set to 1 for one process only
JOBS_VARIABLE = "LINKAGE_JOBS"
#: whether halves are being computed in this process now (the parent's or the
#: child's): halves asked for inside them run here, so at most two processes run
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


def halves(work: Callable[[Sequence[T]], list[R]], items: Sequence[T],
           least: int = MIN_ITEMS) -> list[R]:
    """``work(items)``, as ``work`` of the first half followed by ``work`` of the second
    (``work`` must give one result per item, and each half must be computable alone);
    in one process when there are fewer than ``least`` items (a fork costs a few ms)."""
    global _busy
    if _busy or len(items) < max(2, least) or not _forking():
        return work(items)
    middle = len(items) // 2
    first, second = items[:middle], items[middle:]
    read_end, write_end = os.pipe()
    parent = os.getpid()
    pid = os.fork()
    if pid == 0:  # the child: compute, send, and leave without any clean-up of the parent's
        status = 1
        _busy = True
        try:
            _die_with(parent)
            os.close(read_end)
            with os.fdopen(write_end, "wb") as out:
                pickle.dump(work(second), out, protocol=pickle.HIGHEST_PROTOCOL)
            status = 0
        finally:
            os._exit(status)
    os.close(write_end)
    _busy = True
    try:
        head = work(first)
    except BaseException:
        os.close(read_end)
        os.kill(pid, signal.SIGKILL)
        os.waitpid(pid, 0)
        raise
    finally:
        _busy = False
    with os.fdopen(read_end, "rb") as inp:
        data = inp.read()
    _, status = os.waitpid(pid, 0)
    tail = None
    if status == 0:
        try:
            tail = pickle.loads(data)
        except Exception:
            tail = None
    if tail is None or len(tail) != len(second):
        tail = work(second)
    return head + tail
