"""``python -m experiments``: every experiment in turn, then ``REPORT.md``.

Options as for each experiment (``--quick``, ``--out``, ``--workers``, ``--seed``, ``--trials``),
plus ``--only NAME ...``. Each experiment's wall time, the machine's load average when it started
(other work on the machine slows it down) and the total go to ``runtime.json`` in the results
folder (the report quotes them); the report is then rebuilt from the CSVs. With ``--only``, the
other experiments' records of an earlier run at the same settings are kept, and the total is the
sum of the experiments' times. An experiment of an optional peer that is not installed
(its module's ``unavailable()`` says why) is skipped with that message, and listed under
``skipped`` in runtime.json.
"""

from __future__ import annotations

import argparse
import dataclasses
import importlib
import json
import os
import platform
import time

from experiments.common import SEED, make_options, record_results, results_folder
from testbed.atomic import write_json
from testbed.cli.common import reports_errors

# Cheap ones first, so that a failure surfaces early; Table 1-3 (the longest) last.
EXPERIMENTS = ("table4_repetition", "figure1_ga", "figure2_hybrid", "unmodelled_errors",
               "frames_and_tracker", "real_style", "cell_constraints", "criteria_comparison",
               "peer_figaroh", "table1_efficiency")


@reports_errors
def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m experiments", description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true")
    parser.add_argument("--out", default=None)
    parser.add_argument("--workers", type=int, default=0)
    parser.add_argument("--seed", type=int, default=SEED)
    parser.add_argument("--trials", type=int, default=None)
    parser.add_argument("--only", nargs="+", choices=EXPERIMENTS, default=list(EXPERIMENTS))
    args = parser.parse_args(argv)
    options = make_options(args.quick, args.out, args.workers, args.seed, args.trials)
    with results_folder(options.out):
        return _run(options, args.only)


def _run(options, only: list[str]) -> int:
    """Run the experiments ``only`` into the claimed folder, then the runtime record and report."""
    from testbed.bench.single_core import pin_one_core
    from testbed.progress import IntervalProgress

    pin_one_core()
    settings = {"quick": options.quick, "seed": options.seed, "trials": options.trials,
                "workers": options.workers}
    times, load, skipped = {}, {}, {}
    start = time.perf_counter()
    for name in only:
        print(f"{name}: {'quick' if options.quick else 'full'} budgets -> {options.out}", flush=True)
        load[name] = round(os.getloadavg()[0], 2)
        begin = time.perf_counter()
        module = importlib.import_module(f"experiments.{name}")
        missing = getattr(module, "unavailable", lambda: None)()
        if missing is not None:
            skipped[name] = missing
            print(f"{name}: skipped: {missing}", flush=True)
        else:
            with IntervalProgress(name):
                module.run(_options_of(module, options))
        times[name] = round(time.perf_counter() - begin, 1)
        record_results(options.out)  # a run killed later still knows these files as its own
        print(f"{name}: {times[name]:.1f} s", flush=True)
    total = round(time.perf_counter() - start, 1)
    # read at the end, so that a run of other experiments that finished meanwhile is kept
    earlier_times, earlier_load = _earlier(options.out / "runtime.json", settings, only)
    times, load = earlier_times | times, earlier_load | load
    if len(only) < len(EXPERIMENTS):
        total = round(sum(times.values()), 1)
    order = [n for n in EXPERIMENTS if n in times]
    write_json(options.out / "runtime.json", {
        "experiments_s": {n: times[n] for n in order}, "total_s": total,
        "load_average_at_start": {n: load.get(n) for n in order}, **settings,
        "cpu_count": os.cpu_count(), "python": platform.python_version(),
        "machine": platform.machine(), "code_commit": _commit(),
        **({"skipped": skipped} if skipped else {}),
    })
    from experiments import report

    report.write_paper_report(options.out)
    print(f"all experiments: {total:.1f} s; report {options.out / 'REPORT.md'}")
    return 0


def _options_of(module, options):
    """The options an experiment runs with: an experiment that writes a whole dataset and report
    of its own (``FOLDER``) writes them into that subfolder, beside the paper's tables."""
    folder = getattr(module, "FOLDER", None)
    return options if folder is None else dataclasses.replace(options, out=options.out / folder)


def _commit() -> str | None:
    """The git commit of the code that ran (None outside a git checkout)."""
    import subprocess

    try:
        done = subprocess.run(["git", "rev-parse", "HEAD"], capture_output=True, text=True,
                              cwd=os.path.dirname(__file__), timeout=10, check=True)
    except (OSError, subprocess.SubprocessError):
        return None
    return done.stdout.strip() or None


def _earlier(path, settings: dict, rerun: list[str]) -> tuple[dict, dict]:
    """Times and load averages of the experiments not rerun, from an earlier runtime.json at the
    same settings (none otherwise)."""
    if not path.is_file() or len(rerun) == len(EXPERIMENTS):
        return {}, {}
    earlier = json.loads(path.read_text(encoding="utf-8"))
    if any(earlier.get(k) != v for k, v in settings.items()):
        return {}, {}
    keep = [n for n in earlier.get("experiments_s", {}) if n not in rerun]
    loads = earlier.get("load_average_at_start", {})
    return ({n: earlier["experiments_s"][n] for n in keep}, {n: loads.get(n) for n in keep})


if __name__ == "__main__":
    raise SystemExit(main())
