"""Workers never outlive a run and never make it hang: SIGTERM, Ctrl-C, a killed parent or a killed
worker stop every local worker process; a Dask cluster that loses its workers or its scheduler
ends the run with a message; a long stage whose output is not a terminal reports progress.

Worker processes are found through /proc (the children of the command's process), so the tests
need Linux.
"""

from __future__ import annotations

import contextlib
import os
import re
import signal
import subprocess
import sys
import threading
import time
from pathlib import Path

import pytest
from hang_guard import HANG_GUARD_S

from testbed.errors import WorkerError

pytestmark = pytest.mark.skipif(not Path("/proc/self/stat").exists(), reason="needs /proc")

LONG_PLAN = ["testbed", "plan", "--scenario", "geometric", "--m", "6", "--planner", "gradient",
             "--budget", "4000", "--workers", "2", "--quiet"]
ROOT = Path(__file__).resolve().parent.parent


@pytest.fixture
def start(tmp_path):
    """Start ``python -m argv…`` in ``tmp_path``; whatever a failed test leaves running is killed."""
    started: list[subprocess.Popen] = []

    def start(argv: list[str], **env) -> subprocess.Popen:
        environment = {k: v for k, v in os.environ.items() if not k.startswith("TESTBED_")}
        environment |= {"PYTHONPATH": str(ROOT), **env}
        started.append(subprocess.Popen([sys.executable, "-m", *argv], stdout=subprocess.PIPE,
                                        stderr=subprocess.PIPE, text=True, cwd=tmp_path,
                                        env=environment))
        return started[-1]

    yield start
    for process in started:
        for pid in [process.pid, *children(process.pid)]:
            with contextlib.suppress(OSError):
                os.kill(pid, signal.SIGKILL)
        process.wait()
        process.stdout.close()
        process.stderr.close()


def children(pid: int) -> list[int]:
    """The live processes whose parent is ``pid``."""
    found = []
    for entry in os.listdir("/proc"):
        if entry.isdigit():
            state = _state(int(entry))
            if state is not None and state[1] == pid and state[0] != "Z":
                found.append(int(entry))
    return found


def workers_of(process: subprocess.Popen, count: int = 2) -> list[int]:
    """Wait until the command has started ``count`` worker processes; returns their pids."""
    deadline = time.monotonic() + HANG_GUARD_S
    while time.monotonic() < deadline:
        found = children(process.pid)
        if len(found) >= count:
            time.sleep(0.5)  # let them start working
            return children(process.pid)
        assert process.poll() is None, process.communicate()
        time.sleep(0.1)
    raise AssertionError(f"no {count} workers after {HANG_GUARD_S} s")


def still_running(pids: list[int], grace_s: float = 15.0) -> list[int]:
    """The pids that are still running (not gone, not zombies) after up to ``grace_s``.

    Called once the command has ended: a worker that obeys is then killed already (its parent's
    death or its signal), and is gone as soon as the kernel schedules it, milliseconds however busy
    the machine; the grace is only how long an orphan, which would go on working, is given to show.
    """
    deadline = time.monotonic() + grace_s
    while True:
        alive = [pid for pid in pids if (_state(pid) or ("Z",))[0] != "Z"]
        if not alive or time.monotonic() > deadline:
            return alive
        time.sleep(0.1)


def _state(pid: int) -> tuple[str, int] | None:
    """(state letter, parent pid) from /proc/PID/stat; None if the process is gone."""
    try:
        text = Path(f"/proc/{pid}/stat").read_text()
    except OSError:
        return None
    fields = text.rsplit(")", 1)[1].split()
    return fields[0], int(fields[1])


@pytest.mark.parametrize(("signum", "status", "message"), [
    (signal.SIGTERM, 143, "stopped by SIGTERM"),
    (signal.SIGINT, 130, "interrupted (Ctrl-C)"),
])
def test_a_signal_stops_a_plan_and_every_worker(start, tmp_path, signum, status, message):
    process = start(LONG_PLAN + ["--out", str(tmp_path / "p.csv")])
    workers = workers_of(process)
    process.send_signal(signum)
    out, err = process.communicate(timeout=HANG_GUARD_S)
    assert process.returncode == status, err
    assert err.startswith(message) and "Traceback" not in err
    assert still_running(workers) == []
    assert list(tmp_path.iterdir()) == []  # nothing half-written


def test_sigterm_stops_a_campaign_and_every_worker(start, tmp_path):
    out = tmp_path / "campaign"
    process = start(["testbed.campaign", "--quick", "--no-render", "--no-export", "--workers", "2", "--out",
                     str(out)])
    workers = workers_of(process)
    process.terminate()
    _, err = process.communicate(timeout=HANG_GUARD_S)
    assert process.returncode == 143, err
    assert "stopped by SIGTERM" in err and "--resume --out DIR" in err and "Traceback" not in err
    assert still_running(workers) == []
    assert not list(out.rglob(".*.tmp"))


@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="PR_SET_PDEATHSIG is Linux's")
def test_workers_die_with_a_parent_killed_outright(start, tmp_path):
    process = start(LONG_PLAN + ["--out", str(tmp_path / "p.csv")])
    workers = workers_of(process)
    process.kill()
    process.communicate(timeout=HANG_GUARD_S)
    assert still_running(workers) == []


def test_a_worker_killed_mid_run_ends_the_run_with_a_message(start, tmp_path):
    process = start(LONG_PLAN + ["--out", str(tmp_path / "p.csv")])
    workers = workers_of(process)
    os.kill(workers[0], signal.SIGKILL)
    _, err = process.communicate(timeout=HANG_GUARD_S)
    assert process.returncode == 2, err
    assert err.startswith("error: a worker process died while running its task")
    assert "Traceback" not in err
    assert still_running(workers) == []


def test_a_closed_output_pipe_ends_quietly_with_141(start, tmp_path):
    process = start(["testbed", "plan", "--scenario", "geometric", "--m", "3", "--planner",
                     "random", "--budget", "20", "--workers", "1", "--quiet", "--out",
                     str(tmp_path / "p.csv")])
    process.stdout.close()  # like `| head -0`: nobody reads what the command prints
    err = process.stderr.read()
    assert process.wait(timeout=HANG_GUARD_S) == 141
    assert err == ""


def test_a_long_stage_reports_progress_at_intervals_when_not_on_a_terminal(start, tmp_path):
    process = start(["testbed", "plan", "--scenario", "geometric", "--m", "6", "--planner",
                     "gradient", "--budget", "60", "--workers", "1", "--out", str(tmp_path / "p.csv")],
                    TESTBED_PROGRESS_INTERVAL_S="0.3")
    _, err = process.communicate(timeout=HANG_GUARD_S)
    assert process.returncode == 0, err
    lines = [line for line in err.splitlines() if line.startswith("[gradient: descents]")]
    assert len(lines) >= 2, err
    assert all(re.fullmatch(r"\[gradient: descents\] \d+/\d+ tasks, \d+ s elapsed", line)
               for line in lines)
    assert "\r" not in err  # no bar: a log gets whole lines


def map_within(executor, fn, tasks):
    """``executor.map`` in a thread, so that a regression that hangs fails instead."""
    outcome: dict = {}

    def run() -> None:
        try:
            outcome["result"] = executor.map(fn, tasks)
        except BaseException as exc:  # noqa: BLE001 - re-raised in the test's thread
            outcome["error"] = exc

    thread = threading.Thread(target=run, daemon=True)
    thread.start()
    thread.join(HANG_GUARD_S)
    assert not thread.is_alive(), f"the map still waits after {HANG_GUARD_S} s"
    if "error" in outcome:
        raise outcome["error"]
    return outcome["result"]


def _nap(seconds: float) -> float:
    time.sleep(seconds)
    return seconds


@pytest.fixture
def local_cluster():
    distributed = pytest.importorskip("distributed")
    cluster = distributed.LocalCluster(n_workers=1, threads_per_worker=1, processes=False,
                                       dashboard_address=None)
    yield cluster
    cluster.close()


def test_a_dask_cluster_that_loses_every_worker_ends_the_run_with_a_message(local_cluster):
    from testbed.executors.dask_cluster import DaskExecutor

    executor = DaskExecutor(local_cluster.scheduler_address, timeout_s=1.5)
    threading.Timer(0.8, local_cluster.scale, args=(0,)).start()
    with pytest.raises(WorkerError, match="has had no worker for 1.5 s with .* tasks unfinished"), \
            executor:
        map_within(executor, _nap, [0.4] * 10)


def test_a_dask_cluster_that_loses_its_scheduler_ends_the_run_with_a_message(local_cluster):
    from testbed.executors.dask_cluster import DaskExecutor

    executor = DaskExecutor(local_cluster.scheduler_address, timeout_s=1.5)
    threading.Timer(0.8, local_cluster.close).start()
    with pytest.raises(WorkerError, match="lost the Dask scheduler at .* tasks unfinished"), executor:
        map_within(executor, _nap, [0.4] * 10)
