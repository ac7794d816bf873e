"""Results that cannot be right are not reported: identification checks its inputs against the
parameters and its residuals against the tracker's σ (χ² of 3m − p degrees of freedom), and
validation refuses a σ that makes it meaningless."""

from __future__ import annotations

import dataclasses
import re
import warnings
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
from kr270 import on_kr270
from scipy import stats

from testbed.cli import identify as identify_command
from testbed.cli import validate as validate_command
from testbed.errors import InputError, PlausibilityError, PlausibilityWarning
from testbed.estimator import identification, plausibility
from testbed.estimator.estimator_model import EstimatorModel
from testbed.estimator.gauss_newton import levenberg_marquardt
from testbed.estimator.identification import identify
from testbed.planning.random_plans import best_random_plan
from testbed.pose_set import LOAD_COLUMNS, POSITION_COLUMNS, PoseSet
from testbed.truth.laser_tracker import LaserTracker
from testbed.truth.simulated_robot import SimulatedRobot
from testbed.truth.true_robot import TrueRobot
from testbed.validation.monte_carlo import check_validation_sigma, validate_plan

EXAMPLE = Path(__file__).resolve().parents[1] / "results" / "example-geometric"


def _measured(name: str, sigma: float = 0.03, gravity: bool = False, seed: int = 3, m: int = 12):
    """An ``m``-experiment plan of the scenario measured on a robot drawn from its truth spec."""
    scenario = on_kr270(name)
    rng = np.random.default_rng(seed)
    plan = best_random_plan(scenario, m, rng, draws=30)
    spec = dataclasses.replace(scenario.truth, gravity=gravity)
    truth = SimulatedRobot(TrueRobot.draw(rng, spec, scenario.robot), scenario.robot)
    return scenario, plan, truth, LaserTracker(sigma).measure(truth, plan, rng)


@pytest.fixture(scope="module")
def combined_gravity():
    return _measured("combined", gravity=True)


def _cli(tmp_path, frame: pd.DataFrame, scenario: str, *extra) -> tuple[int, str, Path]:
    path, out = tmp_path / "tracker.csv", tmp_path / "identified.csv"
    frame.to_csv(path, index=False)
    status = identify_command.main(["--measurements", str(path), "--scenario", scenario,
                                    "--out", str(out), *extra])
    return status, out


def _refused(capsys, status) -> str:
    err = capsys.readouterr().err
    assert status == 2 and err.startswith("error: ") and "Traceback" not in err
    return err


@pytest.mark.parametrize(("unit", "factor"), [("metres", 1e-3), ("centimetres", 0.1),
                                              ("inches", 1 / 25.4), ("micrometres", 1e3)])
def test_positions_in_another_unit_are_named_with_the_factor_that_fixes_them(
        tmp_path, capsys, unit, factor):
    frame = pd.read_csv(EXAMPLE / "measurements.csv")
    frame[list(POSITION_COLUMNS)] *= factor
    status, out = _cli(tmp_path, frame, "geometric")
    err = _refused(capsys, status)
    assert f"they look like {unit}" in err and f"multiply x_mm, y_mm, z_mm by {1 / factor:g}" in err
    assert not out.exists()


def test_positions_in_the_trackers_frame_are_refused_before_gauss_newton_fails(tmp_path, capsys):
    frame = pd.read_csv(EXAMPLE / "measurements.csv")
    frame[list(POSITION_COLUMNS)] += [300.0, -200.0, 100.0]  # 374 mm: a tracker's frame origin
    err = _refused(capsys, _cli(tmp_path, frame, "geometric")[0])
    # four significant digits: 374.0 mm prints as 374
    assert re.search(r"a median 37\d(\.\d)? mm from where the nominal model puts the SMR", err)
    assert "give them in the robot's base frame" in err


def test_loaded_rows_given_to_a_geometric_identification_are_refused(combined_gravity, tmp_path,
                                                                    capsys):
    _, plan, _, frame = combined_gravity
    err = _refused(capsys, _cli(tmp_path, frame, "geometric")[0])
    loaded = int(np.sum(np.any(plan.wrench.as_array != 0, axis=1)))
    assert f"{loaded} row(s) are loaded" in err and "have no joint compliance" in err
    assert "use a loaded scenario (elastostatic or combined) or drop the load columns" in err


def test_compliances_asked_of_unloaded_rows_say_why_they_are_unseen(combined_gravity):
    _, _, _, frame = combined_gravity
    with pytest.raises(InputError) as info:
        identify(frame.drop(columns=list(LOAD_COLUMNS)), on_kr270("combined"))
    message = str(info.value)
    assert "no row is loaded" in message and "k2, k3, k4, k5, k6 are to be identified" in message
    assert "shows only in the deflection a load causes" in message


def test_gravity_in_the_truth_is_refused_with_sigma_hat_against_sigma(combined_gravity, tmp_path,
                                                                      capsys):
    scenario, _, _, frame = combined_gravity
    with pytest.raises(PlausibilityError) as info:
        identify(frame, scenario)
    message = str(info.value)
    with pytest.warns(PlausibilityWarning):  # the same fit, reported anyway
        result = identify(frame, scenario, accept_residuals=True)
    assert f"sigma-hat = {result.sigma_hat_mm:.4g} mm" in message and result.sigma_hat_mm > 0.5
    assert "against the stated sigma = 0.03 mm" in message and "on 22 degrees of freedom" in message
    assert "gravity on in the truth" in message and "--accept-residuals" in message
    status, out = _cli(tmp_path, frame, "combined")
    assert "cannot come from the tracker's noise" in _refused(capsys, status)
    assert not out.exists()


def test_accepted_residuals_are_reported_with_a_warning(combined_gravity, tmp_path, capsys):
    scenario, _, _, frame = combined_gravity
    with pytest.warns(PlausibilityWarning, match="Reported anyway, as asked"):
        identify(frame, scenario, accept_residuals=True)
    status, out = _cli(tmp_path, frame, "combined", "--accept-residuals")
    assert status == 0 and out.is_file()
    err = capsys.readouterr().err
    assert err.startswith("warning: ") and "sigma-hat" in err and "Traceback" not in err


def test_one_wrong_row_is_named_as_the_likely_cause():
    frame = pd.read_csv(EXAMPLE / "measurements.csv")
    frame.loc[4, "y_mm"] += 2.0  # a mistyped reading
    # its share depends on the plan's leverage at row 5: 71 % in the example's plan
    with pytest.raises(PlausibilityError, match=r"row 5 alone holds [5-9]\d% of the misfit"):
        identify(frame, on_kr270("geometric"))


def test_noise_above_the_stated_sigma_names_the_trackers_sigma():
    scenario, _, _, frame = _measured("geometric", sigma=0.06)
    with pytest.raises(PlausibilityError, match=r"noise is larger than stated.*--sigma-mm"):
        identify(frame, scenario)
    assert identify(frame, scenario, sigma_mm=0.06).sigma_hat_mm == pytest.approx(0.06, rel=0.4)


def test_loaded_rows_that_fit_worse_than_the_unloaded_are_named(rng):
    # 36 poses: with 12, the 14 parameters absorb so much of the loaded rows' error that their
    # misfit exceeds the unloaded rows' 3x for one or two seeds of 8 only; with 36, for 10 of 10
    scenario, plan, _, frame = _measured("combined", m=36)
    loaded = np.any(plan.wrench.as_array != 0, axis=1)
    assert 0 < loaded.sum() < len(plan)
    shake = rng.normal(0.0, 0.3, (loaded.sum(), 3))  # loaded poses read before they settled
    frame.loc[loaded, list(POSITION_COLUMNS)] += shake
    with pytest.raises(PlausibilityError, match=r"the loaded rows fit [\d.]+ times worse"):
        identify(frame, scenario)


@pytest.fixture(scope="module")
def combined():
    return _measured("combined")


def test_flipped_loads_are_named_by_their_negative_compliances(combined):
    scenario, _, _, frame = combined
    frame = frame.assign(fz_N=-frame["fz_N"])  # pushing up instead of pulling down
    good = identify(combined[3], scenario)
    with pytest.warns(PlausibilityWarning, match="loads' sign is probably flipped"):
        flipped = identify(frame, scenario, accept_residuals=True)  # fits as well, k flipped
    assert flipped.rms_mm == pytest.approx(good.rms_mm, rel=1e-6)
    with pytest.raises(PlausibilityError, match=r"k2 = -.* are negative beyond their noise"):
        identify(frame, scenario)


def test_loads_in_kilonewtons_are_named_by_their_thousandfold_compliances(combined):
    scenario, _, _, frame = combined
    frame = frame.assign(fz_N=frame["fz_N"] / 1000)
    with pytest.raises(PlausibilityError, match=r"a median (99\d|1e\+03) times the robot file.s: the "
                                                r"loads look like kN"):
        identify(frame, scenario)


def test_correct_campaigns_give_the_chi2_statistic_and_pass(rng):
    """400 noise draws on one plan: Σ‖r‖²/σ² has the mean and the law of χ²(3m − p)."""
    scenario, plan, truth, _ = _measured("geometric")
    model = EstimatorModel.nominal(scenario.parameters, scenario.robot)
    true_mm = truth.smr_positions_mm(plan)
    measured = true_mm + 0.03 * rng.standard_normal((400, *true_mm.shape))
    core = levenberg_marquardt(model, plan, measured)
    statistic = np.sum(core.residuals_mm**2, axis=(1, 2)) / 0.03**2
    dof = 3 * len(plan) - len(model.parameters)
    assert abs(statistic.mean() - dof) < 5 * np.sqrt(2 * dof / statistic.size)
    assert stats.kstest(statistic, stats.chi2(dof).cdf).pvalue > 1e-3
    for residuals in core.residuals_mm:
        plausibility.check_residuals(residuals, plan, len(model.parameters), 0.03, "trial")


def test_the_refusal_starts_at_the_chi2_quantile():
    plan = PoseSet.unloaded(np.zeros((12, 6)))
    dof, sigma = 36 - 9, 0.03
    unit = np.full((12, 3), 1 / 6.0)  # Σ unit² = 1
    quantile = stats.chi2.isf(1e-6, dof)
    below, above = (np.sqrt(quantile * f) * sigma * unit for f in (1 - 1e-9, 1 + 1e-9))
    plausibility.check_residuals(below, plan, 9, sigma, "just below")
    with pytest.raises(PlausibilityError):
        plausibility.check_residuals(above, plan, 9, sigma, "just above")


def test_noise_free_data_pass_a_zero_sigma_and_noisy_data_do_not():
    frame = pd.read_csv(EXAMPLE / "measurements.csv")
    scenario, _, _, clean = _measured("geometric", sigma=0.0)
    assert identify(clean, scenario, sigma_mm=0.0).rms_mm < 1e-8
    with pytest.raises(PlausibilityError, match="stated sigma = 0 mm"):
        identify(frame, on_kr270("geometric"), sigma_mm=0.0)


def test_monte_carlo_trials_do_not_run_the_residual_check(combined_gravity, monkeypatch):
    """The hot loop pays nothing: validation studies the truth's errors, it does not refuse them."""
    scenario, plan, truth, _ = combined_gravity

    def refuse(*args, **kwargs):
        raise AssertionError("the residual check ran inside the Monte-Carlo trials")

    monkeypatch.setattr(plausibility, "check_residuals", refuse)
    monkeypatch.setattr(identification, "check_residuals", refuse)
    result = validate_plan(plan, scenario, truth, LaserTracker(0.03), trials=4, seed=0)
    # gravity's misfit, recorded per trial: ten times the tracker's sigma and more (0.5 mm here)
    assert result.frame["rms_residual_mm"].min() > 10 * 0.03


@pytest.mark.parametrize("sigma", [0.0, np.inf, np.nan])
def test_validation_refuses_a_sigma_that_makes_it_meaningless(sigma):
    with pytest.raises(InputError, match="sigma > 0 and finite"):
        check_validation_sigma(sigma)


def test_validate_plan_refuses_a_noise_free_tracker():
    scenario, plan, truth, _ = _measured("geometric", sigma=0.0)
    with pytest.raises(InputError, match="predicted and empirical rho0 are both 0"):
        validate_plan(plan, scenario, truth, LaserTracker(0.0), trials=3)


@pytest.mark.parametrize(("sigma", "message"), [("0", "sigma > 0 and finite, got 0.0 mm"),
                                                ("inf", "sigma_mm must be finite and >= 0"),
                                                ("nan", "sigma_mm must be finite and >= 0")])
def test_validate_command_refuses_a_degenerate_sigma(tmp_path, capsys, sigma, message):
    out = tmp_path / "mc.csv"
    status = validate_command.main(["--plan", str(EXAMPLE / "plan.csv"), "--scenario",
                                    "geometric", "--trials", "2", "--seed", "0",
                                    "--sigma-mm", sigma, "--out", str(out)])
    err = capsys.readouterr().err
    # 0 passes the option's type and is refused by the validation; inf and nan by the option itself
    # (argparse's usage line, then the error naming the option)
    assert status == 2 and message in err and "Traceback" not in err
    assert err.startswith("error: ") if sigma == "0" else "error: argument --sigma-mm: " in err
    assert not out.exists()


def test_warnings_are_not_raised_for_a_good_campaign():
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        identify(EXAMPLE / "measurements.csv", on_kr270("geometric"))
