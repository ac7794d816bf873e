"""``python -m testbed.campaign``: plan, simulate, identify, validate, render and report."""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

from testbed.campaign.config import DEFAULT_SCENARIO, PlanSection, RunSection, ValidationSection
from testbed.cli.common import reports_errors
from testbed.cli.outputs import check_output_folder
from testbed.scenario import SCENARIOS

# --quick's budgets, for what the configuration leaves at its default: a value the config file or
# an option gives explicitly wins, and config.toml records what ran. The planner's are its own
# (Planner.quick_settings).
QUICK = {"trials": 200}


def _parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="python -m testbed.campaign",
        description="Run a whole calibration campaign: plan the poses, simulate the tracker "
        "measurements in MuJoCo, identify with pinocchio's nominal model, validate rho0 by "
        "Monte-Carlo, render the poses and write a report.",
    )
    parser.add_argument("--robot", type=Path, metavar="PATH",
                        help="MJCF file of the robot, a serial arm in menagerie's conventions with "
                        "an 'smr' site (default: the config file's [robot] model, else the KR 270)")
    parser.add_argument("--scenario", choices=tuple(SCENARIOS), default=None,
                        help=f"default: {DEFAULT_SCENARIO} (or the config file's)")
    parser.add_argument("--config", type=Path, help="TOML file with any setting of the campaign")
    parser.add_argument("--planner", help="random, gradient, genetic, hybrid (default), exchange")
    parser.add_argument("--m", type=int, help=f"number of measurements (default {PlanSection.m}, "
                        "or more on a robot whose identified parameters need them: twice as many "
                        "equations as parameters)")
    parser.add_argument("--repeat", type=int, metavar="K", help="plan m/K poses, measure each K times")
    parser.add_argument("--trials", type=int, metavar="N",
                        help=f"Monte-Carlo trials (default {ValidationSection.trials})")
    parser.add_argument("--seed", type=int, metavar="S",
                        help=f"seed of every random choice (default {RunSection.seed})")
    parser.add_argument("--workers", type=int, metavar="W", help="local processes, 0 = all cores")
    parser.add_argument("--dask", metavar="ADDRESS", help="scheduler of an existing Dask cluster")
    parser.add_argument("--out", type=Path, metavar="DIR",
                        help="results folder (default results/<scenario>-<UTC timestamp>)")
    parser.add_argument("--quick", action="store_true", help="small budgets for a first look")
    parser.add_argument("--no-render", action="store_true", help="skip the pose snapshots")
    parser.add_argument("--no-export", action="store_true",
                        help="skip what goes back to the robot (the measuring program in program/)")
    parser.add_argument("--resume", action="store_true",
                        help="finish the interrupted campaign in --out with its saved configuration")
    return parser


@reports_errors(resume_hint="an interrupted campaign continues with: python -m testbed.campaign "
                            "--resume --out DIR")
def main(argv: list[str] | None = None) -> int:
    from testbed.campaign.folder import check_folder
    from testbed.campaign.run import Campaign
    from testbed.errors import InputError

    args = _parser().parse_args(argv)
    if args.resume:
        if args.out is None:
            raise InputError("--resume needs --out DIR, the folder of the campaign to finish")
        given = [o for o in ("robot", "scenario", "config", "planner", "m", "repeat", "trials", "seed")
                 if getattr(args, o) is not None] + (["quick"] if args.quick else [])
        if given:
            raise InputError(f"--resume continues the saved configuration; drop --{', --'.join(given)}")
        campaign = Campaign.from_folder(check_folder(args.out, resume=True), run_options(args),
                                        progress=True)
    else:
        config = resolved_config(args)
        out = args.out or Path("results") / (
            f"{config.scenario.name}-{time.strftime('%Y%m%dT%H%M%SZ', time.gmtime())}")
        folder = check_folder(out, resume=False)
        check_output_folder("--out", out)  # and that it can be created and written
        campaign = Campaign(config, folder, progress=True)
    if campaign.dask:  # a mistyped address is refused now, not after the first stage
        from testbed.executors.dask_cluster import check_address

        check_address(campaign.dask)
    summary = campaign.run()
    from testbed.campaign.summary import terminal_lines

    for line in terminal_lines(summary, campaign.folder.root):
        print(line)
    return 0


def resolved_config(args: argparse.Namespace):
    """The configuration a new campaign runs: the file's (or the defaults) under the options.

    ``--quick`` shrinks only what neither the file nor an option sets: an explicit value wins.
    """
    from testbed.campaign.config import load_config, merge
    from testbed.campaign.planner_settings import quick_settings

    config = load_config(args.config, args.scenario, args.robot)
    overrides: dict = {"plan": {}, "validation": {}, "run": run_options(args)}
    if args.quick:
        if not _set_in_file(args.config, "validation", "trials"):
            overrides["validation"]["trials"] = QUICK["trials"]
        elif args.trials is None:
            print(f"[campaign] --quick keeps [validation] trials = {config.validation.trials} "
                  f"of {args.config}: an explicit setting wins over --quick", file=sys.stderr)
        overrides["plan"]["settings"] = quick_settings(args.planner or config.plan.planner,
                                                       config.plan.settings)
    for key, section in (("planner", "plan"), ("m", "plan"), ("repeat", "plan"),
                         ("trials", "validation"), ("seed", "run")):
        if getattr(args, key) is not None:
            overrides[section][key] = getattr(args, key)
    return merge(config, {k: v for k, v in overrides.items() if v}, source="command line")


def run_options(args: argparse.Namespace) -> dict:
    """The ``[run]`` keys the options give (``--workers``, ``--dask``, ``--no-render``,
    ``--no-export``): how a
    campaign runs, not what it computes, so a resumed one takes them too."""
    given = {"workers": args.workers, "dask": args.dask, "render": False if args.no_render else None,
             "export": False if args.no_export else None}
    return {key: value for key, value in given.items() if value is not None}


def _set_in_file(path: Path | None, section: str, key: str) -> bool:
    """Whether the configuration file gives ``[section] key`` itself (not left to the default)."""
    if path is None:
        return False
    from testbed.toml_io import read_toml

    table = read_toml(path).get(section, {})
    return isinstance(table, dict) and key in table


if __name__ == "__main__":
    sys.exit(main())
