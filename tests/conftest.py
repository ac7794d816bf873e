"""Shared fixtures: the robot, the estimator's nominal chain, seeded generators."""

from __future__ import annotations

import os
from pathlib import Path

# One BLAS thread per process, set before numpy loads its library: the suite runs two workers on
# two cores (pyproject.toml), and each worker's default thread pool fights the other's for them
# (a 1800 x 50 QR took 130-270 ms with the pools, 8 ms on one thread). The commands the tests
# start inherit it. A user's setting wins.
for _variable in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_variable, "1")

import numpy as np  # noqa: E402  (after the thread setting)
import pytest  # noqa: E402

from testbed.estimator.serial_chain import SerialChain  # noqa: E402
from testbed.robot.robot_model import load_robot  # noqa: E402


@pytest.fixture(scope="session")
def robot():
    return load_robot()


@pytest.fixture(scope="session")
def chain(robot):
    return SerialChain.from_robot(robot)


@pytest.fixture
def rng():
    return np.random.default_rng(20261214)


# --- the quick study: every experiment at --quick budgets ---------------------------------------
# Running every experiment at --quick budgets (tests/test_experiments.py, test_real_style.py) takes
# about as long as the rest of the suite together, so its tests carry the marker ``study`` (every
# test that reads the ``quick_experiments`` fixture) and run as their own command, ``pytest -m
# study``: the plain ``pytest`` (pyproject.toml: ``-m "not study"``) leaves them out, and CI runs
# both (.ci/run). Where the study's tests are selected, the study starts in the background as
# early as the suite knows it will be needed, and the tests that read its tables wait for it
# (with the hang guard) when they come:
# - on one process, as soon as tests that read those tables are collected; those tests then run
#   last, and the run has used the other core meanwhile;
# - under pytest-xdist (the suite's default, pyproject.toml), in the controller at the start, since
#   its workers each collect every test; the workers read the folder from their ``workerinput``
#   and wait for the run's status file.
QUICK_EXPERIMENTS = ["-m", "experiments", "--quick", "--workers", "2"]
_STATUS = "status.txt"  # the run's exit status, written when it ends


def _xdist_controller(config) -> bool:
    return bool(getattr(config.option, "numprocesses", None)) and not hasattr(config, "workerinput")


def pytest_configure(config):
    if _xdist_controller(config) and _reads_the_tables(config):
        config.stash[_QUICK] = _start_quick_experiments()


def pytest_configure_node(node):  # xdist's hook, on the controller, for each worker it starts
    started = node.config.stash.get(_QUICK, None)
    if started is not None:
        node.workerinput["testbed_quick_experiments"] = str(started[1])


@pytest.hookimpl(tryfirst=True)  # before ``-m`` deselects by the marker it adds
def pytest_collection_modifyitems(session, config, items):
    readers = [item for item in items if "quick_experiments" in getattr(item, "fixturenames", ())]
    for item in readers:
        item.add_marker(pytest.mark.study)
    if not readers or not _selects_the_study(config):
        return
    items[:] = [item for item in items if item not in readers] + readers
    if not hasattr(config, "workerinput"):
        config.stash[_QUICK] = _start_quick_experiments()


def _selects_the_study(config) -> bool:
    """Whether ``-m`` asks for the study's tests (``pytest -m study``); the default ``not study``
    and an expression that does not name it leave them out."""
    expression = config.getoption("markexpr", "") or ""
    return "study" in expression and "not study" not in expression


def _reads_the_tables(config) -> bool:
    """Whether the session may run the study's tests (the controller does not collect)."""
    if not _selects_the_study(config):
        return False
    args = [arg for arg in config.args if not arg.startswith("-")]
    return not args or any("test_experiments" in arg or "test_real_style" in arg
                           or Path(arg).is_dir() for arg in args)


def _start_quick_experiments():
    """``python -m experiments --quick`` started in the background: (process, folder, log); its
    exit status lands in the folder's status file when it ends."""
    import subprocess
    import sys
    import tempfile

    root = Path(tempfile.mkdtemp(prefix="testbed-quick-experiments-"))
    log = (root / "log.txt").open("w")
    env = os.environ | {"PYTHONPATH": str(Path(__file__).resolve().parent.parent)}
    command = [sys.executable, *QUICK_EXPERIMENTS, "--out", str(root / "paper")]
    run = (f"import subprocess; status = subprocess.call({command!r}); "
           f"open({str(root / _STATUS)!r}, 'w').write(str(status))")
    process = subprocess.Popen([sys.executable, "-c", run], stdout=log, stderr=subprocess.STDOUT,
                               env=env)
    return process, root, log


def pytest_unconfigure(config):
    started = config.stash.get(_QUICK, None)
    if started is not None:
        import shutil

        process, root, log = started
        if process.poll() is None:  # the run was cut short (-x, Ctrl-C): its tables are not needed
            process.kill()
        process.wait()
        log.close()
        shutil.rmtree(root, ignore_errors=True)


@pytest.fixture(scope="session")
def quick_experiments(pytestconfig):
    """The folder of every experiment run once at --quick budgets."""
    import time

    from hang_guard import HANG_GUARD_S

    given = getattr(pytestconfig, "workerinput", {}).get("testbed_quick_experiments")
    if given is None and _QUICK not in pytestconfig.stash:  # a worker of a controller that did not
        pytestconfig.stash[_QUICK] = _start_quick_experiments()  # expect it: start it here
    root = Path(given) if given is not None else pytestconfig.stash[_QUICK][1]
    status, deadline = root / _STATUS, time.monotonic() + HANG_GUARD_S
    while not status.is_file() and time.monotonic() < deadline:
        time.sleep(0.2)
    assert status.is_file() and status.read_text() == "0", (root / "log.txt").read_text(
        encoding="utf-8")
    return root / "paper"


_QUICK = pytest.StashKey[tuple]()
