"""A campaign under faults: concurrent runs, kills at every stage, edited and damaged folders.

Every campaign here is the same small geometric one (a random planner's few hundred plans, 40
Monte-Carlo trials in chunks of 10, one process, no rendering), so that a kill or a fault can be
compared file for file with the uninterrupted run.
"""

from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys
import threading
import time
from pathlib import Path

import pytest
from hang_guard import HANG_GUARD_S

from testbed.campaign.__main__ import main
from testbed.campaign.config import load_config
from testbed.campaign.folder import check_folder
from testbed.campaign.lock import check_unlocked, folder_lock
from testbed.campaign.run import Campaign

CONFIG = """\
[scenario]
name = "geometric"
[plan]
planner = "random"
settings = { plans = 300, plans_per_task = 100 }
[validation]
trials = 40
chunk_trials = 10
[run]
seed = 7
workers = 1
render = false
"""
# The files whose bytes are a campaign's results (plan.json and summary.json also hold wall times).
RESULTS = ["config.toml", "truth.json", "plan.csv", "measurements.csv", "identified.csv",
           "mc_trials.csv"]

# Runs the campaign of config file argv[1] into folder argv[2] once (without its report), so that
# the processes it forks start with every import and cache a run needs; then for each line it
# reads, ``[point, log, *argv]``, forks a process that runs the campaign ``argv`` with its output
# in ``log`` and SIGKILLs itself at that point (where a stage's files are written and its record
# is not, or inside a stage), and answers with that process's exit code (-9: killed there; 99:
# the run never reached the point).
KILLER = """
import contextlib, json, os, signal, sys
import testbed.planning.plan as plan_module
from testbed.campaign import record, run
from testbed.campaign.__main__ import main

def die(*args, **kwargs):
    os.kill(os.getpid(), signal.SIGKILL)

def dying(original, when):
    def wrapper(self, *args, **kwargs):
        if when(*args):
            die()
        return original(self, *args, **kwargs)
    return wrapper

def kill_at(point):
    Record = record.CampaignRecord
    if point == "setup":                  # config.toml written, not yet the first record
        Record.save = die
    elif point == "plan-half":            # plan.csv written, plan.json not
        plan_module.write_json = die
    elif point == "chunk-write":          # chunk 1's temporary file written, not renamed
        replace = os.replace
        def replace_or_die(source, target):
            if str(target).endswith("trials_00001.csv"):
                die()
            return replace(source, target)
        os.replace = replace_or_die
    elif point == "chunk":                # chunks 0 and 1 recorded, chunk 2 written, not recorded
        Record.finish_chunk = dying(Record.finish_chunk, lambda index: index == 2)
    elif point == "report":               # every stage recorded, summary.json written, no report
        run.Campaign._report = die
    else:                                 # the stage's files written, its record not
        Record.finish = dying(Record.finish, lambda name, *rest: name == point)

report, run.Campaign._report = run.Campaign._report, lambda self, summary: None
with contextlib.redirect_stdout(sys.stderr):
    assert main(["--config", sys.argv[1], "--out", sys.argv[2]]) == 0
run.Campaign._report = report

for line in sys.stdin:
    point, log, *argv = json.loads(line)
    pid = os.fork()
    if pid == 0:
        try:
            out = os.open(log, os.O_WRONLY | os.O_CREAT | os.O_TRUNC)
            os.dup2(out, 1)
            os.dup2(out, 2)
            kill_at(point)
            main(argv)
        finally:
            os._exit(99)
    print(os.waitstatus_to_exitcode(os.waitpid(pid, 0)[1]), flush=True)
"""
# Two campaigns released at the same moment: each says it is ready, then waits for the go file.
RACER = """
import sys, time
from pathlib import Path
from testbed.campaign.__main__ import main

Path(sys.argv[1]).touch()
while not Path(sys.argv[2]).exists():
    time.sleep(0.001)
sys.exit(main(sys.argv[3:]))
"""


@pytest.fixture(scope="module")
def config_file(tmp_path_factory) -> Path:
    path = tmp_path_factory.mktemp("config") / "campaign.toml"
    path.write_text(CONFIG)
    return path


@pytest.fixture(scope="module")
def straight(tmp_path_factory, config_file) -> Path:
    """The folder of the uninterrupted campaign."""
    out = tmp_path_factory.mktemp("straight") / "campaign"
    Campaign(load_config(config_file), check_folder(out, resume=False)).run()
    return out


class Stop(KeyboardInterrupt):
    pass


@pytest.fixture(scope="module")
def stopped(tmp_path_factory, config_file) -> Path:
    """A campaign stopped in its Monte-Carlo stage after two of its four chunks."""
    out = tmp_path_factory.mktemp("stopped") / "campaign"

    def stop_after_two(done: int) -> None:
        if done == 2:
            raise Stop

    with pytest.raises(Stop):
        Campaign(load_config(config_file), check_folder(out, resume=False)).run(on_chunk=stop_after_two)
    return out


def copy_of(folder: Path, tmp_path: Path) -> Path:
    return Path(shutil.copytree(folder, tmp_path / "copy"))


def contents(folder: Path) -> dict:
    """Every file under ``folder`` by its relative path, with its bytes, but the lock's holder note
    (a refused run that had to take the lock to look has written its own).
    """
    return {str(p.relative_to(folder)): p.read_bytes() for p in sorted(folder.rglob("*"))
            if p.is_file() and p.name != "campaign.lock"}


def figures(folder: Path) -> dict:
    """The summary without its wall times."""
    summary = json.loads((folder / "summary.json").read_text())
    return {k: v for k, v in summary.items() if not k.startswith("time_") and k != "versions"}


def assert_same_results(folder: Path, reference: Path, files=RESULTS) -> None:
    assert figures(folder) == figures(reference)
    assert figures(folder)["trials"] == 40
    for name in files:
        assert (folder / name).read_bytes() == (reference / name).read_bytes(), name


def resume(folder: Path, capsys) -> tuple[int, str]:
    status = main(["--resume", "--out", str(folder)])
    return status, capsys.readouterr().err


# --- one run at a time ----------------------------------------------------------------------


def test_two_campaigns_started_at_once_on_one_folder_exactly_one_runs(tmp_path, config_file, straight):
    out, go = tmp_path / "race", tmp_path / "go"
    seeds = (7, 8)  # different settings, so that a mixed folder would show
    racers = [subprocess.Popen(
        [sys.executable, "-c", RACER, str(tmp_path / f"ready{seed}"), str(go), "--config",
         str(config_file), "--seed", str(seed), "--out", str(out)],
        stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True) for seed in seeds]
    deadline = time.monotonic() + HANG_GUARD_S
    while not all((tmp_path / f"ready{seed}").exists() for seed in seeds):
        assert time.monotonic() < deadline and all(r.poll() is None for r in racers)
        time.sleep(0.01)
    go.touch()
    finished = {seed: (racer, *racer.communicate(timeout=HANG_GUARD_S))
                for seed, racer in zip(seeds, racers, strict=True)}
    status = {seed: racer.returncode for seed, (racer, _, _) in finished.items()}
    assert sorted(status.values()) == [0, 2], [err for _, _, err in finished.values()]
    seed = next(s for s in seeds if status[s] == 0)
    refused = next(err for s, (_, _, err) in finished.items() if status[s] == 2)
    winner_pid = finished[seed][0].pid
    assert f"campaign folder {out} is in use by another run (pid {winner_pid} on " in refused
    reference = straight
    if seed != 7:
        reference = tmp_path / "reference"
        config = load_config(config_file).replace("run", seed=seed)
        Campaign(config, check_folder(reference, resume=False)).run()
    assert_same_results(out, reference)
    assert contents(out).keys() == contents(reference).keys()


def test_a_run_on_a_folder_in_use_is_refused_and_writes_nothing(tmp_path, capsys, config_file, stopped):
    folder = copy_of(stopped, tmp_path)
    with folder_lock(folder):
        before = contents(folder)
        assert main(["--config", str(config_file), "--out", str(folder)]) == 2
        assert f"campaign folder {folder} is in use by another run (pid {os.getpid()} on " in (
            capsys.readouterr().err)
        assert resume(folder, capsys)[0] == 2
        assert contents(folder) == before


def test_worker_processes_forked_under_the_lock_do_not_hold_it(tmp_path):
    """A worker orphaned by a killed campaign must not keep the folder locked."""
    import multiprocessing
    from concurrent.futures import ProcessPoolExecutor

    with ProcessPoolExecutor(1, mp_context=multiprocessing.get_context("fork")) as pool:
        with folder_lock(tmp_path):
            assert pool.submit(os.getpid).result() != os.getpid()  # forked while the lock is held
        check_unlocked(tmp_path)  # the worker still lives; it closed its copy of the lock


# --- a kill at every stage ------------------------------------------------------------------


# Where KILLER kills, in the order a campaign reaches them.
KILL_POINTS = ["setup", "truth", "plan-half", "plan", "measure", "identify", "chunk-write", "chunk",
               "validate", "render", "export", "report"]


def test_a_campaign_killed_at_each_stage_in_turn_resumes_to_the_uninterrupted_numbers(
        tmp_path, capsys, config_file, straight):
    """One campaign SIGKILLed at every kill point in turn, each run resuming the one killed before
    it (so every stage is killed once and resumed once); the last resume ends with the
    uninterrupted run's bytes.
    """
    out = tmp_path / "killed"
    argv = ["--config", str(config_file), "--out", str(out)]
    killer = subprocess.Popen([sys.executable, "-c", KILLER, str(config_file), str(tmp_path / "warm")],
                              stdin=subprocess.PIPE, stdout=subprocess.PIPE, text=True)
    guard = threading.Timer(HANG_GUARD_S, killer.kill)  # a hang ends the killer: '' below
    guard.start()
    try:
        for point in KILL_POINTS:
            log = tmp_path / f"{point}.log"
            killer.stdin.write(json.dumps([point, str(log), *argv]) + "\n")
            killer.stdin.flush()
            assert killer.stdout.readline().strip() == "-9", (point, log.read_text())
            assert (out / "campaign.lock").is_file() and not (out / "report.md").exists(), point
            if point == "chunk-write":  # a real kill mid-write: a temporary file, no chunk file
                assert list((out / "mc_chunks").glob(".trials_00001.csv.*.tmp"))
                assert not (out / "mc_chunks" / "trials_00001.csv").exists()
            if point == "validate":  # this run resumed the one killed at "chunk"
                assert "trials_00002.csv was written but not recorded" in log.read_text()
            for parent in (out, out / "mc_chunks"):  # what a kill in the middle of a write leaves
                if parent.is_dir():
                    (parent / ".half.csv.x8k2.tmp").write_text("trial,err")
            argv = ["--resume", "--out", str(out)]  # the killed run's lock does not stand in the way
    finally:
        guard.cancel()
        killer.stdin.close()
        killer.wait()
    status, err = resume(out, capsys)
    assert status == 0, err
    assert_same_results(out, straight)
    assert not list(out.rglob(".*.tmp"))


# --- a folder changed between runs ----------------------------------------------------------


@pytest.mark.parametrize(("before", "after", "change"), [
    ("seed = 7", "seed = 3", "[run] seed 7 → 3"),
    ("sigma_mm = 0.03", "sigma_mm = 0.05", "[scenario] sigma_mm 0.03 → 0.05"),
    ("trials = 40", "trials = 30", "[validation] trials 40 → 30"),
])
def test_resume_after_editing_config_toml_is_refused_naming_the_key(
        tmp_path, capsys, stopped, before, after, change):
    folder = copy_of(stopped, tmp_path)
    text = (folder / "config.toml").read_text()
    assert before in text
    (folder / "config.toml").write_text(text.replace(before, after))
    untouched = contents(folder)
    status, err = resume(folder, capsys)
    assert status == 2
    assert f"{folder / 'config.toml'} was edited after the run started: {change}" in err
    used = "no finished stage has used them" if "validation" in change else (
        "the truth, plan, measure, identify stages ran with the old settings")
    assert used in err
    assert contents(folder) == untouched


def test_resume_after_changing_only_how_the_campaign_runs_goes_on(tmp_path, capsys, stopped, straight):
    folder = copy_of(stopped, tmp_path)
    text = (folder / "config.toml").read_text()
    (folder / "config.toml").write_text(text.replace('dask = ""', 'dask = "tcp://nowhere:8786"'))
    assert main(["--resume", "--out", str(folder), "--dask", ""]) == 0, capsys.readouterr().err
    assert_same_results(folder, straight, files=[f for f in RESULTS if f != "config.toml"])


@pytest.mark.parametrize(("name", "stage"), [("truth.json", "truth"), ("plan.csv", "plan"),
                                             ("measurements.csv", "measure")])
def test_resume_with_a_tampered_stage_file_is_refused_naming_its_stage(
        tmp_path, capsys, stopped, name, stage):
    folder = copy_of(stopped, tmp_path)
    path = folder / name
    text = path.read_text()
    digit = next(c for c in reversed(text) if c in "123456789")
    cut = text.rindex(digit)
    path.write_text(text[:cut] + str(int(digit) - 1) + text[cut + 1:])
    untouched = contents(folder)
    status, err = resume(folder, capsys)
    assert status == 2
    assert f"{path} does not match the hash recorded by the {stage} stage" in err
    assert contents(folder) == untouched


def test_resume_with_a_deleted_stage_file_is_refused(tmp_path, capsys, stopped):
    folder = copy_of(stopped, tmp_path)
    (folder / "identified.csv").unlink()
    status, err = resume(folder, capsys)
    assert status == 2 and "identified.csv, written by the identify stage, is missing" in err


def _truncate(path: Path) -> None:
    path.write_text("".join(path.read_text().splitlines(keepends=True)[:5]))


def _garble(path: Path) -> None:
    path.write_bytes(b"\xff\xfe\x00 not a table")


def _rename_columns(path: Path) -> None:
    lines = path.read_text().splitlines(keepends=True)
    path.write_text(lines[0].replace("trial", "run") + "".join(lines[1:]))


def _replace_by_chunk_zero(path: Path) -> None:
    shutil.copy(path.with_name("trials_00000.csv"), path)


@pytest.mark.parametrize(("damage", "note"), [
    (_truncate, "is truncated (4 of 10 trials)"),
    (_garble, "is unreadable ("),
    (_rename_columns, "has no trial column (columns run, err_x_mm"),
    (_replace_by_chunk_zero, "holds trials other than 10-19"),
    (Path.unlink, "was deleted"),
])
def test_a_damaged_chunk_file_is_redone_and_said(tmp_path, capsys, stopped, straight, damage, note):
    folder = copy_of(stopped, tmp_path)
    damage(folder / "mc_chunks" / "trials_00001.csv")
    status, err = resume(folder, capsys)
    assert status == 0, err
    assert f"mc_chunks/trials_00001.csv {note}" in err and "redoing that chunk" in err
    assert_same_results(folder, straight)


# --- folders a run cannot use ---------------------------------------------------------------


def _old_format(folder: Path) -> None:
    record = json.loads((folder / "campaign.json").read_text())
    (folder / "campaign.json").write_text(json.dumps({**record, "format": "testbed-campaign-1"}))


def _invalid_sigma(folder: Path) -> None:
    path = folder / "config.toml"
    path.write_text(path.read_text().replace("sigma_mm = 0.03", "sigma_mm = -1.0"))


@pytest.mark.parametrize(("spoil", "message"), [
    (_old_format, "is of format 'testbed-campaign-1', not 'testbed-campaign-2'"),
    (lambda f: (f / "campaign.json").write_text("{ not json"), "is not a campaign record"),
    (lambda f: (f / "campaign.json").write_text('{"format": "testbed-campaign-2", "stages": []}'),
     "is not a campaign record (a part of it is missing or malformed)"),
    (_invalid_sigma, "sigma_mm"),
    (lambda f: (f / "config.toml").unlink(), "does not exist"),
])
def test_a_folder_that_cannot_be_resumed_is_refused_saying_what_to_do(
        tmp_path, capsys, stopped, spoil, message):
    folder = copy_of(stopped, tmp_path)
    spoil(folder)
    untouched = contents(folder)
    status, err = resume(folder, capsys)
    assert status == 2 and message in err
    assert f"the campaign in {folder} cannot be resumed" in err and "another --out" in err
    assert contents(folder) == untouched


def test_resume_of_a_folder_a_run_left_before_its_config_is_refused(tmp_path, capsys):
    with folder_lock(tmp_path):  # a run claimed the folder and was stopped at once
        pass
    assert resume(tmp_path, capsys) == (2, f"error: --resume needs the folder of an earlier campaign; "
                                           f"{tmp_path} has no campaign.json (it is empty): start the "
                                           f"campaign without --resume\n")


def test_a_new_campaign_on_an_earlier_ones_folder_is_refused(tmp_path, capsys, config_file, stopped):
    folder = copy_of(stopped, tmp_path)
    untouched = contents(folder)
    assert main(["--config", str(config_file), "--out", str(folder)]) == 2
    assert ("exists and is an earlier campaign; nothing was overwritten: continue it with --resume, "
            "choose another --out, or delete the folder") in capsys.readouterr().err
    assert contents(folder) == untouched


def test_an_output_path_that_is_a_file_is_refused(tmp_path, capsys, config_file):
    path = tmp_path / "results"
    path.write_text("keep me")
    assert main(["--config", str(config_file), "--out", str(path)]) == 2
    assert "is a file; nothing was overwritten: choose another --out" in capsys.readouterr().err
    assert resume(path, capsys) == (2, f"error: --resume needs the folder of an earlier campaign; "
                                       f"{path} is a file\n")
    assert path.read_text() == "keep me"
