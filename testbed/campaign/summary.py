"""A finished campaign's headline figures (``summary.json``): the prediction, its check, the times."""

from __future__ import annotations

import json
import platform
from pathlib import Path

import numpy as np
import pandas as pd

import testbed
from testbed.campaign.config import CampaignConfig
from testbed.campaign.folder import CampaignFolder
from testbed.robot.robot_model import KR270_MJCF, model_label
from testbed.table_io import read_csv


def campaign_summary(config: CampaignConfig, folder: CampaignFolder, validation, record: dict) -> dict:
    """The summary of a campaign whose stages are all recorded.

    Args:
        config: The campaign's configuration.
        folder: Its folder, with the plan, the identified parameters and the Monte-Carlo trials.
        validation: The campaign's :class:`~testbed.validation.monte_carlo.MonteCarloValidation`.
        record: The stage records (``campaign.json``).
    """
    from testbed.criteria.registry import CRITERIA
    from testbed.estimator.weighting import describe
    from testbed.validation.rms_interval import rms_confidence_interval

    trials = read_csv(folder.trials)
    empirical, low, high = rms_confidence_interval(trials["err_mm"].to_numpy())
    estimate = np.asarray(record["stages"]["identify"]["estimate"])
    after = validation.model.predict_mm(estimate, validation.test.q_rad, validation.test.wrench)
    plan_meta = json.loads(folder.plan_json.read_text(encoding="utf-8"))
    plan_b = validation.weighted_plan_b  # weighted by the tracker's covariances, as ρ0 is
    classical = {name: float(fn(plan_b)) for name, (fn, _) in CRITERIA.items() if name != "rho0"}
    predicted = validation.predicted_rho0_mm
    summary = {
        "scenario": config.scenario.name,
        "robot": model_label(config.robot.path or KR270_MJCF),
        "parameters": list(validation.model.parameters.names),
        "m": len(validation.experiments),
        "repeat": config.plan.repeat,
        "planner": config.plan.planner,
        "planner_evaluations": record["stages"]["plan"]["evaluations"],
        "seed": config.run.seed,
        "trials": int(len(trials)),
        "sigma_mm": config.scenario.sigma_mm,
        "tracker": describe(validation.tracker.noise),
        "frame": validation.model.frame.name,
        "merges": list(validation.scenario.merges),
        "rho0_predicted_mm": predicted,
        "rho0_empirical_mm": empirical,
        "rho0_ci95_mm": [low, high],
        "rho0_ratio": empirical / predicted,
        "predicted_inside_ci95": bool(low <= predicted <= high),  # as prediction_holds
        "error_before_mm": validation.uncalibrated_error_mm,
        "error_after_mm": float(np.linalg.norm(after[0] - validation.truth_test_mm)),
        "conditioning": validation.conditioning,
        "criteria": classical,
        "plan_rho0_mm": plan_meta["rho0_mm"],
    }
    if "export" in record["stages"]:
        summary["program"] = record["stages"]["export"]["program"]
        summary["calibrated"] = record["stages"]["export"]["calibrated"]
        if "compensation" in record["stages"]["export"]:
            summary["compensation"] = record["stages"]["export"]["compensation"]
    for name, stage in record["stages"].items():
        summary[f"time_{name}_s"] = stage["time_s"]
    summary["versions"] = _library_versions()
    return summary


def prediction_holds(summary: dict) -> bool:
    """Whether the predicted ρ0 lies inside the Monte-Carlo 95 % interval of the empirical one."""
    low, high = summary["rho0_ci95_mm"]
    return bool(low <= summary["rho0_predicted_mm"] <= high)


def why_it_fails(summary: dict) -> str:
    """What a prediction outside its interval means: an error the model lacks, or, when it misses
    by less than twice the interval's half-width, possibly the one campaign in twenty that a 95 %
    interval misses by chance (where nearly all such misses land)."""
    cause = ("the model does not describe this robot (an unmodelled error, such as gravity in the "
             "truth but not in the model)")
    low, high = summary["rho0_ci95_mm"]
    half_width = (high - low) / 2 / summary["rho0_empirical_mm"]  # relative
    if abs(summary["rho0_ratio"] - 1.0) <= 2 * half_width:
        return (f"{cause}, or this is the one campaign in twenty that a 95 % interval misses by "
                f"chance: more trials ([validation] trials, --trials) tell which")
    return cause


def terminal_lines(summary: dict, root: Path) -> list[str]:
    """What the campaign prints when it finishes: where the report is, the prediction, its
    verdict (as the report's headline gives it) and the errors at the test pose."""
    low, high = summary["rho0_ci95_mm"]
    if prediction_holds(summary):
        verdict = "  prediction holds: rho0 predicted lies inside the Monte-Carlo 95 % interval"
    else:
        verdict = (f"  prediction FAILS: rho0 predicted lies outside the Monte-Carlo 95 % interval; "
                   f"the error at the test pose is {summary['rho0_ratio']:.3g} times the "
                   f"prediction: {why_it_fails(summary)} (see the report)")
    return [
        f"campaign finished: {root}",
        f"  report       {root / 'report.html'}  (and report.md)",
        f"  rho0 predicted  {summary['rho0_predicted_mm']:.5f} mm (Wu et al. eq. 14, m = "
        f"{summary['m']})",
        f"  rho0 empirical  {summary['rho0_empirical_mm']:.5f} mm, 95 % interval "
        f"[{low:.5f}, {high:.5f}] mm over {summary['trials']} trials",
        verdict,
        f"  test pose error before calibration {summary['error_before_mm']:.4f} mm, after "
        f"{summary['error_after_mm']:.5f} mm",
    ]


def _library_versions() -> dict:
    """The versions of the testbed, Python and the libraries whose numbers a campaign depends on."""
    import mujoco
    import pinocchio
    import scipy

    return {"testbed": testbed.__version__, "python": platform.python_version(),
            "numpy": np.__version__, "scipy": scipy.__version__, "pandas": pd.__version__,
            "mujoco": mujoco.__version__, "pinocchio": pinocchio.__version__}
