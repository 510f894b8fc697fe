"""The engines of a sweep: the local pool and a real Dask cluster (two workers, TCP on
loopback) give the same table; a process or worker killed in the middle of a sweep
costs at most the variant it was solving, never the sweep; the work budget holds off
the main thread (where Dask runs tasks)."""

from __future__ import annotations

import os
import signal
import threading
import time

import pytest

from linkage_cli.solving import budget
from linkage_cli.sweep import engines
from linkage_cli.sweep import run as sweep_run
from linkage_cli.sweep.variants import parse_vary

distributed = pytest.importorskip("distributed")

CRANK_ROCKER = "mechanisms/planar-crank-rocker.yaml"
GRID = ["loops[0].links[1].length=3..6:6", "loops[0].links[3].length=3..5:5"]


def _plan(out, file=CRANK_ROCKER, varies=GRID, chunk=4, seconds=60.0):
    return sweep_run.plan(file, [parse_vary(v, grid=True) for v in varies], out,
                          chunk=chunk, seconds=seconds)


def _without_seconds(table) -> list[dict]:
    return [{k: v for k, v in r.items() if k != "seconds"} for r in table.to_pylist()]


@pytest.fixture(scope="module")
def cluster():
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                  protocol="tcp", host="127.0.0.1",
                                  dashboard_address=":0") as c:
        yield c


def test_a_dask_cluster_gives_the_local_pools_table(tmp_path, cluster):
    local, _, _ = sweep_run.run(_plan(tmp_path / "local"), processes=2)
    remote, solved, _ = sweep_run.run(_plan(tmp_path / "dask"),
                                      scheduler=cluster.scheduler_address)
    assert solved == 30 and remote.num_rows == 30
    assert _without_seconds(remote) == _without_seconds(local)
    assert all(r["error"] == "" for r in remote.to_pylist())


def test_a_worker_killed_in_the_middle_leaves_every_variant_in_the_table(tmp_path, cluster):
    plan = _plan(tmp_path / "dask", file="mechanisms/planar-stephenson-six-bar.yaml",
                 varies=["loops[0].links[2].length=2.5..2.7:8"], chunk=1)
    with distributed.Client(cluster.scheduler_address) as client:
        pids = list(client.run(os.getpid).values())
        killed = []

        def kill_one(chunk: int) -> None:
            if not killed:
                os.kill(pids[0], signal.SIGKILL)
                killed.append(chunk)

        table, solved, _ = sweep_run.run(plan, scheduler=cluster.scheduler_address,
                                         on_chunk=kill_one)
    assert killed and solved == 8
    assert sorted(r["variant"] for r in table.to_pylist()) == list(range(8))
    assert all(r["error"] == "" and r["assembles"] is not None for r in table.to_pylist())


def test_a_local_process_that_dies_costs_only_the_variant_it_was_solving(tmp_path, monkeypatch):
    real = engines.solve_variant

    def dies_on_three(template, number, *args):
        if number == 3:
            os.kill(os.getpid(), signal.SIGKILL)
        return real(template, number, *args)

    monkeypatch.setattr(engines, "solve_variant", dies_on_three)
    table, solved, _ = sweep_run.run(_plan(tmp_path / "s", chunk=10), processes=2)
    got = table.to_pylist()
    assert [r["variant"] for r in got] == list(range(30))
    assert got[3]["error"] == "the solving process was killed by signal 9 (out of memory?)"
    assert got[3]["assembles"] is None
    assert all(r["error"] == "" for r in got if r["variant"] != 3)


def test_the_budget_stops_work_off_the_main_thread_and_nothing_after_it():
    caught: list[str] = []

    def spin() -> None:
        try:
            with budget.limited(0.05, None):
                budget.stage("spinning")
                while True:
                    pass
        except budget.BudgetSpent as exc:
            caught.append(str(exc))

    def quick() -> None:
        try:
            with budget.limited(0.2, None):
                pass
            time.sleep(0.4)  # past the seconds: the withdrawn alarm must not fire here
            caught.append("no alarm after the block")
        except budget.BudgetSpent:
            caught.append("an alarm after the block")

    for target in (spin, quick):
        thread = threading.Thread(target=target)
        thread.start()
        thread.join(5)
        assert not thread.is_alive()
    assert caught == ["the work budget of 0.05 s was spent while spinning",
                      "no alarm after the block"]


def test_a_scheduler_that_cannot_be_reached_is_a_usage_error_naming_it(tmp_path, monkeypatch):
    from click.testing import CliRunner

    from linkage_cli.cli import main

    monkeypatch.setattr(engines, "CONNECT_SECONDS", 1.0)
    result = CliRunner().invoke(main, ["sweep", CRANK_ROCKER, "--vary", GRID[0], "--out",
                                       str(tmp_path / "s"), "--scheduler", "tcp://127.0.0.1:1"])
    assert result.exit_code == 2
    assert result.stderr.startswith("error: --scheduler tcp://127.0.0.1:1: ")


def test_a_scheduler_without_dask_installed_says_how_to_install_it(tmp_path, monkeypatch):
    import sys

    from click.testing import CliRunner

    from linkage_cli.cli import main

    monkeypatch.setitem(sys.modules, "distributed", None)
    result = CliRunner().invoke(main, ["sweep", CRANK_ROCKER, "--vary", GRID[0], "--out",
                                       str(tmp_path / "s"), "--scheduler", "tcp://127.0.0.1:1"])
    assert result.exit_code == 2
    assert "pip install 'linkage-cli[cluster]'" in result.stderr
