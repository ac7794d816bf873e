"""predict's positions with their uncertainty, the arm's weight as fitted, and compliances from the
weight alone.

References: the χ² quantile (an isotropic covariance's 95 % radius) and Gaussian draws (any
other's); a Monte-Carlo of 200 refits, each by this file's own Gauss–Newton, whose spread of
predicted positions the predicted std must match within the χ² interval of a sample variance;
the fit's own residuals (predict on the fitted rows of a gravity model); the committed cell
example's measurements; MuJoCo's weighed truth (noise-free, unloaded).
"""

from __future__ import annotations

import dataclasses
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
import scipy.stats
from cell_truth import SHIFT_MM, cell_truth, measurement_table, weightless_cell
from kr270 import on_kr270

from testbed.campaign.config import load_config
from testbed.cli import predict as predict_command
from testbed.errors import InputError
from testbed.estimator.identification import identify
from testbed.estimator.identified_model import IdentifiedModel
from testbed.estimator.identified_model_file import read_identified_model, write_identified_model
from testbed.estimator.merge_relations import merge_relations
from testbed.estimator.position_uncertainty import axis_std_mm, radial_bound_mm
from testbed.planning.random_plans import best_random_plan
from testbed.pose_set import POSITION_COLUMNS, PoseSet, read_measurements
from testbed.robot.wrench import Wrench
from testbed.scenario import get_scenario
from testbed.scenario.model_spec import ModelSpec
from testbed.truth.laser_tracker import LaserTracker
from testbed.truth.simulated_robot import SimulatedRobot
from testbed.truth.true_robot import TrueRobot

EXAMPLE = Path(__file__).resolve().parents[1] / "results" / "example-cell"
SIGMA_MM = 0.03
TRIALS = 200
CHI2_TAIL = 1e-4  # each side, per checked coordinate (15 of them)


def _poses(robot, n: int, seed: int) -> PoseSet:
    rng = np.random.default_rng(seed)
    return PoseSet(robot.random_configurations(rng, n), Wrench.vertical(-rng.uniform(0, 2650, n)))


def test_the_radial_bound_is_the_chi2_radius_when_isotropic_and_holds_95_percent_otherwise():
    sigma = 0.02
    exact = sigma * np.sqrt(scipy.stats.chi2.ppf(0.95, 3))
    assert radial_bound_mm(sigma**2 * np.eye(3)) == pytest.approx(exact, rel=1e-9)
    assert radial_bound_mm(np.diag([1.0, 0.0, 0.0])) == pytest.approx(
        np.sqrt(scipy.stats.chi2.ppf(0.95, 1)), rel=1e-9)
    rng = np.random.default_rng(3)
    draws = 200_000
    for variances in ([1.0, 0.1, 0.01], [1.0, 1.0, 1e-6], [4.0, 2.0, 1.0]):
        turn = np.linalg.qr(rng.normal(size=(3, 3)))[0]
        covariance = turn @ np.diag(variances) @ turn.T
        errors = rng.multivariate_normal(np.zeros(3), covariance, size=draws)
        inside = np.mean(np.linalg.norm(errors, axis=1) <= radial_bound_mm(covariance))
        assert abs(inside - 0.95) < 4 * np.sqrt(0.95 * 0.05 / draws)


def _refits(model, experiments: PoseSet, measured: np.ndarray, start: np.ndarray) -> np.ndarray:
    """Gauss–Newton of T measurement sets (T, m, 3) at once from ``start``: estimates (T, p)."""
    x = np.broadcast_to(start, (len(measured), start.size)).copy()
    for _ in range(6):
        predicted, jac = model.predict_with_jacobian(x[:, None, :], experiments.q_rad,
                                                     experiments.wrench)
        a = jac.reshape(len(x), -1, start.size)
        scale = np.linalg.norm(a, axis=1, keepdims=True)  # mm, rad and rad/(N*m) solve alike
        a = a / scale
        r = (measured - predicted).reshape(len(x), -1, 1)
        step = np.linalg.solve(np.swapaxes(a, 1, 2) @ a, np.swapaxes(a, 1, 2) @ r)[..., 0]
        x = x + step / scale[:, 0, :]
    return x


def test_the_predicted_std_is_the_spread_of_predictions_over_refits_of_noisy_campaigns(
        robot, tmp_path):
    """The cell (gravity, 22 parameters, tracker frame) at the example's estimate: the std
    predict writes, from identified.csv, against the spread over 200 noise draws of the refits'
    predictions at 5 new poses, each coordinate within the χ² interval of a sample variance."""
    scenario = on_kr270(get_scenario("cell"))
    truth = read_identified_model(EXAMPLE / "identified.csv")
    fit, new = _poses(robot, 30, seed=1), _poses(robot, 5, seed=2)
    exact = truth.model.predict_mm(truth.estimate, fit.q_rad, fit.wrench)
    result = identify(measurement_table(fit, exact, robot), scenario, sigma_mm=SIGMA_MM)
    np.testing.assert_allclose(result.estimate, truth.estimate, rtol=1e-8, atol=1e-9)
    path = tmp_path / "identified.csv"
    write_identified_model(path, IdentifiedModel.of(result, scenario))
    identified = read_identified_model(path)
    predicted, covariances = identified.predict_with_covariance(new)
    rng = np.random.default_rng(11)
    noisy = exact + rng.normal(0.0, SIGMA_MM, (TRIALS, *exact.shape))
    estimates = _refits(identified.model, fit, noisy, identified.estimate)
    spread = identified.model.predict_mm(estimates[:, None, :], new.q_rad, new.wrench)
    ratio = np.var(spread, axis=0, ddof=1) / axis_std_mm(covariances) ** 2
    low, high = (scipy.stats.chi2.ppf(q, TRIALS - 1) / (TRIALS - 1)
                 for q in (CHI2_TAIL, 1 - CHI2_TAIL))
    assert np.all((ratio > low) & (ratio < high)), ratio
    inside = np.linalg.norm(spread - predicted, axis=-1) <= radial_bound_mm(covariances)
    assert abs(inside.mean() - 0.95) < 0.03


@pytest.fixture(scope="module")
def example_fit(robot):
    """The committed cell example identified again, on its committed configuration."""
    scenario = on_kr270(load_config(EXAMPLE / "config.toml").scenario)
    result = identify(EXAMPLE / "measurements.csv", scenario)
    return scenario, result


def test_predict_on_the_fitted_rows_of_a_gravity_model_gives_the_fits_residuals(
        example_fit, robot, tmp_path):
    scenario, result = example_fit
    identified, out = tmp_path / "identified.csv", tmp_path / "predicted.csv"
    write_identified_model(identified, IdentifiedModel.of(result, scenario))
    assert "setting,gravity,on" in identified.read_text()
    assert predict_command.main(["--identified", str(identified), "--poses",
                                 str(EXAMPLE / "measurements.csv"), "--allow-extra-columns",
                                 "--out", str(out)]) == 0
    _, measured, _ = read_measurements(EXAMPLE / "measurements.csv", robot)
    predicted = pd.read_csv(out)[list(POSITION_COLUMNS)].to_numpy()
    assert np.max(np.abs(measured - predicted - result.residuals_mm)) < 1e-9
    assert np.max(np.abs(result.residuals_mm)) > 1e-3  # the noise is in them


def test_the_committed_cell_example_predicts_its_own_plan_to_its_residual_rms(example_fit, robot):
    _, result = example_fit
    committed = read_identified_model(EXAMPLE / "identified.csv")
    # each parameter to a millionth of its own standard error (a compliance's is 1e-9 of a
    # length's: one scalar bound would ask the lengths for digits beyond the solver's tolerance)
    np.testing.assert_array_less(np.abs(committed.estimate - result.estimate),
                                 1e-6 * committed.std)
    experiments, measured, _ = read_measurements(EXAMPLE / "measurements.csv", robot)
    residuals = measured - committed.predict_mm(experiments)
    assert np.sqrt(np.mean(residuals**2)) == pytest.approx(result.rms_mm, rel=1e-9)
    weightless = dataclasses.replace(committed, weight=None)
    assert np.sqrt(np.mean((measured - weightless.predict_mm(experiments))**2)) > 0.3


def test_the_predict_command_on_the_committed_cell_example_reads_its_plan_to_the_fits_rms(
        example_fit, robot, tmp_path, capsys):
    """What a user runs: ``predict`` with the committed identified.csv on the committed plan.csv,
    against the committed measurements of that plan."""
    _, result = example_fit
    out = tmp_path / "predicted.csv"
    assert predict_command.main(["--identified", str(EXAMPLE / "identified.csv"), "--poses",
                                 str(EXAMPLE / "plan.csv"), "--out", str(out)]) == 0
    assert "with the arm's weight as fitted" in capsys.readouterr().out
    _, measured, _ = read_measurements(EXAMPLE / "measurements.csv", robot)
    residuals = measured - pd.read_csv(out)[list(POSITION_COLUMNS)].to_numpy()
    assert np.sqrt(np.mean(residuals**2)) == pytest.approx(result.rms_mm, rel=1e-6)
    assert np.max(np.linalg.norm(residuals, axis=1)) < 5 * result.rms_mm


def _without(path: Path, *prefixes: str) -> None:
    """Delete the lines of ``path`` that start with any of ``prefixes``."""
    lines = path.read_text().splitlines(keepends=True)
    path.write_text("".join(line for line in lines if not line.startswith(prefixes)))


WEIGHT_ROWS = ("setting,gravity", "setting,tool.", "setting,compensator")


def test_predict_refuses_a_file_that_states_no_weight_or_no_correlations_naming_the_fix(
        example_fit, tmp_path, capsys):
    scenario, result = example_fit
    path, out = tmp_path / "identified.csv", tmp_path / "out.csv"
    for prefixes, said in ((WEIGHT_ROWS, "does not state whether its joint springs held"),
                           (("setting,tool.",), "missing weight setting(s) tool.mass_kg"),
                           (("correlation,",), "not the correlations")):
        write_identified_model(path, IdentifiedModel.of(result, scenario))
        _without(path, *prefixes)
        assert predict_command.main(["--identified", str(path), "--poses",
                                     str(EXAMPLE / "plan.csv"), "--out", str(out)]) == 2
        error = capsys.readouterr().err
        assert said in error and "identify again" in error, error
        assert not out.exists()
    write_identified_model(path, IdentifiedModel.of(result, scenario))
    path.write_text(path.read_text().replace("setting,gravity,on", "setting,gravity,off"))
    with pytest.raises(InputError, match="the model has no such weight"):
        read_identified_model(path)


def _weighed_unloaded():
    """combined with no loads at all, the weight in the truth and the model, the minimal set."""
    combined = get_scenario("combined")
    return dataclasses.replace(combined, name="weighed-unloaded", parameters="paper9+compliances",
                               max_force_N=0.0, test_force_N=(0.0, 0.0, 0.0), minimal_set=True,
                               model=ModelSpec(gravity=True),
                               truth=dataclasses.replace(combined.truth, gravity=True))


def test_the_arms_weight_alone_identifies_the_compliances_it_turns_and_names_the_others(robot):
    scenario = on_kr270(_weighed_unloaded())
    assert scenario.parameters.compliances.names == ("k2", "k3", "k4", "k5", "k6")
    assert scenario.reduction.unseen == ("k1",)  # a vertical axis: the weight does not turn it
    rng = np.random.default_rng(5)
    plan = best_random_plan(scenario, 24, rng, draws=10)
    assert not plan.is_loaded
    truth = TrueRobot.draw(rng, scenario.truth, robot)
    frame = LaserTracker(0.0).measure(SimulatedRobot.with_cell_loads(truth, robot), plan, rng)
    result = identify(frame, scenario, sigma_mm=SIGMA_MM)
    deviation, params = truth.deviation.as_dict(), result.parameters
    compliance = params.mask("compliance")
    expected = np.array([truth.compliances_rad_per_Nm[s.index] if s.kind == "compliance"
                         else deviation[s.name] for s in params.specs])
    np.testing.assert_allclose(result.estimate[compliance], expected[compliance], rtol=1e-6)
    np.testing.assert_allclose(result.estimate[~compliance], expected[~compliance], atol=1e-8)
    with pytest.raises(InputError, match=r"set \[model\] gravity = true"):
        dataclasses.replace(_weighed_unloaded(), model=ModelSpec(gravity=False))


def test_a_combination_states_the_relation_at_the_estimate_which_a_noise_free_fit_obeys(robot):
    """The weightless cell's truth (tests/cell_truth.py): the base 50 mm and 3° about each axis
    off its nominal place. Its z merges into d1 by the label ``d1 + base.z_mm``, first order:
    at the tilt found the base's x and y take part of it too. The relation at the estimate is
    exact for this linear symmetry: the noise-free fit's d1, base.x and base.y are the truth's
    plus β̂ times the base's true z, to 1e-6 mm, where the label is 0.14–2.6 mm (> 20 σ) off."""
    truth, fit = cell_truth(robot), _poses(robot, 40, seed=1)
    scenario = on_kr270(weightless_cell())
    result = identify(measurement_table(fit, truth.tracker_mm(fit), robot), scenario)
    model = IdentifiedModel.of(result, scenario, fit)
    (relation,) = merge_relations(model.model, model.estimate, ("base.z_mm",), fit)
    deviation = truth.simulated.truth.deviation.as_dict()
    true = {"d1": deviation["d1"], "base.x_mm": SHIFT_MM[0], "base.y_mm": SHIFT_MM[1]}
    first_order = {"d1": 1.0, "base.x_mm": 0.0, "base.y_mm": 0.0}  # the label's
    for name, value in true.items():
        found = model.estimate[model.parameters.index(name)]
        std = model.std[model.parameters.index(name)]
        assert found == pytest.approx(value + relation.coefficients[name] * SHIFT_MM[2], abs=1e-6)
        assert abs(found - value - first_order[name] * SHIFT_MM[2]) > 20 * std
    combination = dict(zip(model.parameters.names, model.combinations, strict=True))
    assert combination["d1"].startswith("d1 + base.z_mm; first order, at this fit's estimate d1 + ")
    assert "base.x_mm; first order, at this fit's estimate base.x_mm" in combination["base.x_mm"]
    assert relation.misfit_mm == 0.0  # a symmetry at the estimate, not only at nominal
