"""Work in a second process (``forked.halves``, ``forked.meanwhile``): the same result
however it is made."""

import os
import subprocess
import sys
import time

import pytest

from linkage_cli.solving import forked

needs_fork = pytest.mark.skipif(not forked._forking(), reason="one CPU or no fork here")


def pids(items):
    return [(item, os.getpid()) for item in items]


@needs_fork
def test_second_half_runs_in_a_child_and_comes_back_in_order():
    items = list(range(20))
    out = forked.halves(pids, items)
    assert [item for item, _ in out] == items
    parent = os.getpid()
    assert {pid for _, pid in out[:10]} == {parent}
    assert {pid for _, pid in out[10:]} != {parent}


def test_few_items_run_here():
    out = forked.halves(pids, list(range(forked.MIN_ITEMS - 1)))
    assert {pid for _, pid in out} == {os.getpid()}


def test_one_job_when_asked(monkeypatch):
    monkeypatch.setenv(forked.JOBS_VARIABLE, "1")
    out = forked.halves(pids, list(range(40)))
    assert {pid for _, pid in out} == {os.getpid()}


def test_a_failing_child_is_made_up_for():
    parent = os.getpid()

    def only_here(items):
        if os.getpid() != parent:
            raise RuntimeError("the child fails")
        return [2 * item for item in items]

    assert forked.halves(only_here, list(range(30))) == [2 * k for k in range(30)]


def test_a_child_that_gives_the_wrong_count_is_made_up_for():
    parent = os.getpid()

    def short_in_child(items):
        return [item + 1 for item in items] if os.getpid() == parent else [0]

    assert forked.halves(short_in_child, list(range(16))) == list(range(1, 17))


def test_an_error_in_the_parents_half_is_raised():
    def fails(items):
        raise ValueError("bad block")

    with pytest.raises(ValueError, match="bad block"):
        forked.halves(fails, list(range(16)))


@needs_fork
@pytest.mark.parametrize("name", ["two-loops-sharing-two-joints", "cyclohexane"])
def test_a_cyclic_solve_gives_the_same_sets_in_one_process(monkeypatch, name):
    """The scan of the cut runs in two halves at once, and beside the union over blocks
    a child finds the private joints' projections, the isolated configurations and
    reach's closed forms; in one process (``LINKAGE_JOBS=1``) every set, reached value,
    isolated configuration and witness is the same."""
    from linkage_cli.solving.solver import solve

    from .examples import EXAMPLES, spec

    mechanism = spec.load(EXAMPLES / f"{name}.yaml")
    both = solve(mechanism)
    monkeypatch.setenv(forked.JOBS_VARIABLE, "1")
    alone = solve(mechanism)
    assert [r.feasible for r in both.joints] == [r.feasible for r in alone.joints]
    assert both.auxiliary == alone.auxiliary
    assert both.reached == alone.reached
    assert both.isolated == alone.isolated
    assert both.witness == alone.witness


@needs_fork
def test_meanwhile_computes_in_a_child_while_the_block_runs():
    parent = os.getpid()
    with forked.meanwhile(lambda: (os.getpid(), list(range(1000)))) as done:
        inside = forked.halves(pids, list(range(20)))  # the child is the second process
        pid, values = done()
    assert pid != parent and values == list(range(1000))
    assert {p for _, p in inside} == {parent}
    assert {p for _, p in forked.halves(pids, list(range(20)))} != {parent}  # free again


def test_meanwhile_in_one_process_computes_when_asked(monkeypatch):
    monkeypatch.setenv(forked.JOBS_VARIABLE, "1")
    calls = []
    with forked.meanwhile(lambda: calls.append(os.getpid()) or 7) as done:
        assert calls == []
        assert done() == 7 and done() == 7
    assert calls == [os.getpid()]


def test_meanwhile_makes_up_for_a_failing_child():
    parent = os.getpid()

    def only_here():
        if os.getpid() != parent:
            raise RuntimeError("the child fails")
        return "here"

    with forked.meanwhile(only_here) as done:
        assert done() == "here"


@needs_fork
def test_meanwhile_kills_a_child_whose_result_is_not_asked_for():
    with pytest.raises(ValueError, match="block fails"):
        with forked.meanwhile(lambda: time.sleep(60)):
            raise ValueError("block fails")
    assert not forked._busy
    assert {p for _, p in forked.halves(pids, list(range(20)))} != {os.getpid()}


@needs_fork
def test_a_large_result_comes_back_whole():
    with forked.meanwhile(lambda: bytes(range(256)) * 20000) as done:  # beyond one pipeful
        assert done() == bytes(range(256)) * 20000


@needs_fork
def test_halves_inside_halves_run_in_their_own_process():
    def nested(items):
        return [{pid for _, pid in forked.halves(pids, list(range(20)))} for _ in items]

    out = forked.halves(nested, list(range(16)))
    assert all(len(inner) == 1 for inner in out)


@needs_fork
@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="PR_SET_PDEATHSIG is Linux's")
def test_the_child_dies_with_its_parent(tmp_path):
    """A parent killed mid-way (a CI timeout, kill -9) leaves no child computing on."""
    marker = tmp_path / "child.pid"
    script = (
        "import os, time\n"
        "from linkage_cli.solving import forked\n"
        "parent = os.getpid()\n"
        "def work(items):\n"
        "    if os.getpid() != parent:\n"
        f"        open({str(marker)!r}, 'w').write(str(os.getpid()))\n"
        "    time.sleep(60)\n"
        "    return list(items)\n"
        "forked.halves(work, list(range(16)))\n")
    proc = subprocess.Popen([sys.executable, "-c", script])
    deadline = time.monotonic() + 20
    while not (marker.exists() and marker.read_text()) and time.monotonic() < deadline:
        time.sleep(0.05)
    child = int(marker.read_text())
    proc.kill()
    proc.wait()
    deadline = time.monotonic() + 10
    while _running(child) and time.monotonic() < deadline:
        time.sleep(0.05)
    assert not _running(child)


def _running(pid: int) -> bool:
    """Whether the process exists and is not a zombie (dead, not yet reaped)."""
    try:
        with open(f"/proc/{pid}/stat") as stat:
            return stat.read().rsplit(")", 1)[1].split()[0] != "Z"
    except FileNotFoundError:
        return False
