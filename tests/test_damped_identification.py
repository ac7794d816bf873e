"""Identification that survives real data: the damped solver, outliers, the covariance scaled by σ̂.

The reference for the damped solver is plain Gauss–Newton, written out here (every step taken,
as the testbed's core took them before the damping).
"""

from __future__ import annotations

import warnings
from pathlib import Path

import numpy as np
import pytest
from scipy import stats

from testbed.cli import identify as identify_command
from testbed.cli import predict as predict_command
from testbed.errors import ConvergenceError, IdentifiabilityError, PlausibilityWarning
from testbed.estimator.estimator_model import EstimatorModel
from testbed.estimator.gauss_newton import levenberg_marquardt
from testbed.estimator.identification import identify
from testbed.estimator.identified_model import IdentifiedModel
from testbed.estimator.identified_model_file import read_identified_model, write_identified_model
from testbed.estimator.information import (
    information_condition_number,
    information_matrix,
    jacobi_scaled,
    scaled_least_squares_step,
)
from testbed.estimator.minimal_set import identifiable_set
from testbed.estimator.weighting import whiten, whitening_at
from testbed.planning.random_plans import best_random_plan
from testbed.pose_set import POSITION_COLUMNS, PoseSet
from testbed.resolution import resolve
from testbed.robot.parameters import Deviation
from testbed.robot.robot_model import KR270_MJCF, load_robot
from testbed.robot.wrench import Wrench
from testbed.truth.laser_tracker import LaserTracker
from testbed.truth.simulated_robot import SimulatedRobot
from testbed.truth.true_robot import TrueRobot
from testbed.validation.monte_carlo import MonteCarloValidation

SMR_OFF_AXIS_MM = 2.4  # the real SMR's distance from the J6 axis that made Gauss–Newton fail


def gauss_newton_reference(model, experiments, measured, weights=None, xtol=1e-10,
                           max_iterations=30):
    """Undamped Gauss–Newton from nominal: estimates (T, p) and which sets converged (T,)."""
    x = np.zeros((len(measured), len(model.parameters)))
    converged = np.zeros(len(measured), dtype=bool)
    for _ in range(max_iterations):
        active = np.flatnonzero(~converged)
        if active.size == 0:
            break
        pred, jac = model.predict_with_jacobian(x[active, None, :], experiments.q_rad,
                                                experiments.wrench)
        w = None if weights is None else weights[active]
        dx, dz, scale = scaled_least_squares_step(whiten(jac, w), whiten(measured[active] - pred, w))
        x[active] += dx
        converged[active] = dz <= xtol * (xtol + np.linalg.norm(scale * x[active], axis=-1))
    return x, converged


def _table(experiments, positions_mm, robot):
    table = experiments.to_frame(robot)
    for column, values in zip(POSITION_COLUMNS, np.asarray(positions_mm).T, strict=True):
        table[column] = values
    return table


# -- the damped solver ---------------------------------------------------------------------------

@pytest.fixture(scope="module")
def smr_near_the_last_axis(tmp_path_factory):
    """The KR 270 with its SMR 2.4 mm off the J6 axis, measured in axis-by-axis sweeps.

    The parameters are the minimal set found on random poses (26 of them); on the sweeps their
    information matrix is conditioned above 1e7. The truth deviates a little in every parameter
    and far along one direction of that matrix (the sixth weakest, mostly θ2 with a1, θ3 and a3,
    its largest angle 0.3 rad): the nominal model puts the SMR a median 31 mm from the truth's,
    within what identify accepts (100 mm), as a hand-written model file of a real arm may.
    Undamped Gauss–Newton has not converged after 30 steps (it does after some hundred); the
    damped solver needs fewer than 15.
    """
    folder = tmp_path_factory.mktemp("arm")
    text = KR270_MJCF.read_text(encoding="utf-8")
    nominal = 'name="smr" pos="0.1 0 0.25"'
    assert nominal in text
    (folder / KR270_MJCF.name).write_text(
        text.replace(nominal, f'name="smr" pos="{SMR_OFF_AXIS_MM / 1000} 0 0.25"'), encoding="utf-8")
    for item in KR270_MJCF.parent.iterdir():  # the meshes the model file names
        if item.name != KR270_MJCF.name:
            (folder / item.name).symlink_to(item)
    robot = load_robot(folder / KR270_MJCF.name)
    params = identifiable_set(robot, geometric=True, compliances=False)
    home = np.deg2rad([0.0, -90.0, 90.0, 0.0, 0.0, 0.0])
    poses = []
    for joint in range(6):
        for value in np.linspace(0.6 * robot.lower_rad[joint], 0.6 * robot.upper_rad[joint], 6):
            pose = home.copy()
            pose[joint] = value
            poses.append(np.clip(pose, robot.lower_rad, robot.upper_rad))
    sweeps = PoseSet(np.array(poses), Wrench.zero((len(poses),)))
    model = EstimatorModel.nominal(params, robot)
    _, b = model.predict_with_jacobian(np.zeros(len(params)), sweeps.q_rad, sweeps.wrench)
    scaled, d = jacobi_scaled(information_matrix(b))
    direction = d * np.linalg.eigh(scaled)[1][:, 5]
    angles = np.array([spec.unit == "rad" for spec in params.specs])
    rng = np.random.default_rng(1)
    x = (np.where(angles, np.deg2rad(0.05), 0.5) * rng.standard_normal(len(params))
         + 0.3 * direction / np.max(np.abs(direction[angles])))
    truth = TrueRobot(Deviation.from_dict(dict(zip(params.names, x, strict=True)),
                                          robot.parameters), np.zeros(6))
    simulated = SimulatedRobot(truth, robot)
    return robot, params, model, sweeps, simulated, x, float(information_condition_number(b))


def test_gauss_newton_fails_and_the_damped_solver_recovers_the_truth_with_an_smr_off_the_axis(
        smr_near_the_last_axis):
    robot, params, model, sweeps, simulated, true_x, conditioning = smr_near_the_last_axis
    assert conditioning > 1e7
    measured = simulated.smr_positions_mm(sweeps)
    try:
        _, gn_converged = gauss_newton_reference(model, sweeps, measured[None])
        assert not gn_converged[0]
    except IdentifiabilityError:  # its step reached a singular normal matrix: failed too
        pass
    result = identify(_table(sweeps, measured, robot), params, robot=robot, sigma_mm=0.03)
    assert result.converged and result.stop_reason in ("step", "gradient")
    assert 1 < result.iterations < 15 and result.damping < 1e-6 and result.cost < 1e-12
    assert np.max(np.abs(result.residuals_mm)) < 1e-6
    new = PoseSet(robot.random_configurations(np.random.default_rng(1), 20),
                        Wrench.zero((20,)))
    predicted = model.predict_mm(result.estimate, new.q_rad, new.wrench)
    assert np.max(np.linalg.norm(predicted - simulated.smr_positions_mm(new), axis=-1)) < 1e-6
    lengths = np.array([spec.unit == "mm" for spec in params.specs])
    assert np.max(np.abs(result.estimate - true_x)[lengths]) < 1e-6  # [mm]


@pytest.mark.parametrize("name", ["geometric", "elastostatic", "combined", "cell"])
def test_damped_and_plain_gauss_newton_agree_where_both_converge(name):
    robot = load_robot(KR270_MJCF)
    scenario = resolve(name, robot)
    plan = best_random_plan(scenario, 12, np.random.default_rng(3), draws=20)
    truth = TrueRobot.draw(np.random.default_rng(4), scenario.truth, robot,
                           scenario.tracker)
    simulated = (SimulatedRobot.with_cell_loads(truth, robot) if scenario.truth.gravity
                 else SimulatedRobot(truth, robot))
    validation = MonteCarloValidation.prepare(plan, scenario, simulated,
                                              LaserTracker.for_scenario(scenario, truth.tracker), 5)
    measured = np.stack([validation.tracker.observe(validation.truth_plan_mm,
                                                    validation.trial_rng(i)) for i in range(4)])
    model = validation.model
    weights = whitening_at(validation.tracker.noise, model.frame.beam_mm(measured))
    plain, plain_converged = gauss_newton_reference(model, plan, measured, weights)
    damped = levenberg_marquardt(model, plan, measured, weights=weights)
    assert plain_converged.all() and damped.converged.all()
    assert set(damped.stop_reason) <= {"step", "gradient", "cost"}
    difference = np.abs(damped.estimate - plain)  # relative to each parameter's size
    assert np.all(difference <= 1e-9 * np.max(np.abs(plain), axis=0)), (
        difference / np.max(np.abs(plain), axis=0), damped.stop_reason, damped.damping,
        damped.iterations)


def test_each_set_keeps_its_own_damping_and_stopping(smr_near_the_last_axis):
    robot, _, model, sweeps, simulated, _, _ = smr_near_the_last_axis
    truth = simulated.smr_positions_mm(sweeps)
    noise = np.random.default_rng(5).normal(0.0, 0.03, (3,) + truth.shape)
    sets = np.concatenate([truth[None], truth + noise])
    together = levenberg_marquardt(model, sweeps, sets)
    for t in range(len(sets)):
        alone = levenberg_marquardt(model, sweeps, sets[t : t + 1])
        np.testing.assert_array_equal(together.estimate[t], alone.estimate[0])
        assert together.iterations[t] == alone.iterations[0]
        assert together.damping[t] == alone.damping[0]
        assert together.stop_reason[t] == alone.stop_reason[0]
    limited = levenberg_marquardt(model, sweeps, sets[:1], max_iterations=2)
    assert limited.stop_reason[0] == "iterations" and not limited.converged[0]
    with pytest.raises(ConvergenceError, match="did not converge in 2 iterations"):
        identify(_table(sweeps, truth, robot), model.parameters, robot=robot, max_iterations=2)


# -- outliers -------------------------------------------------------------------------------------

@pytest.fixture(scope="module")
def thirty_poses():
    """The geometric scenario's 30 poses measured with σ = 0.03 mm, one of them 1 mm off."""
    robot = load_robot(KR270_MJCF)
    scenario = resolve("geometric", robot)
    rng = np.random.default_rng(8)
    plan = best_random_plan(scenario, 30, rng, draws=5)
    truth = TrueRobot.draw(rng, scenario.truth, robot)
    clean = LaserTracker(0.03).measure(SimulatedRobot(truth, robot), plan, rng)
    planted = clean.copy()
    planted.loc[16, "y_mm"] += 1.0  # row 17 of the file
    return scenario, clean, planted


def test_a_planted_1_mm_outlier_is_flagged_and_dropped_only_when_asked(thirty_poses):
    scenario, clean, planted = thirty_poses
    assert identify(clean, scenario).outliers == ()
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", PlausibilityWarning)
        listed = identify(planted, scenario, accept_residuals=True, covariance="stated")
    assert len(listed.residuals_mm) == 30 and listed.dropped == ()
    assert [(o.row, o.target) for o in listed.outliers[:1]] == [(17, "smr")]
    assert listed.outliers[0].normalised > 10
    refit = identify(planted, scenario, drop_outliers=1)
    assert [o.row for o in refit.dropped] == [17] and len(refit.residuals_mm) == 29
    assert 17 not in refit.rows and refit.outliers == ()
    without = identify(planted.drop(index=16).reset_index(drop=True), scenario)
    np.testing.assert_allclose(refit.estimate, without.estimate, rtol=1e-12, atol=0)
    np.testing.assert_allclose(refit.std, without.std, rtol=1e-12)
    assert identify(clean, scenario, drop_outliers=3).dropped == ()  # nothing to drop


def test_normalised_residuals_are_the_rows_studentised_residuals(thirty_poses):
    scenario, clean, _ = thirty_poses
    result = identify(clean, scenario)
    # under the error model 3 t² is χ²(3): its mean is 3 - the row's share of the p parameters
    assert np.mean(result.normalised**2) == pytest.approx(1.0, abs=0.3)
    # the deleted residual of a linear fit: refit without row i and predict it
    i = 5
    without = identify(clean.drop(index=i).reset_index(drop=True), scenario)
    model = EstimatorModel.nominal(scenario.parameters, scenario.robot)
    plan = PoseSet.from_frame(clean.iloc[[i]][[c for c in clean.columns
                                                     if c.startswith("q")]], scenario.robot)
    predicted = model.predict_mm(without.estimate, plan.q_rad, plan.wrench)[0]
    _, jac = model.predict_with_jacobian(without.estimate, plan.q_rad, plan.wrench)
    deleted = clean.loc[i, list(POSITION_COLUMNS)].to_numpy(dtype=float) - predicted
    cov = 0.03**2 * np.eye(3) + jac[0] @ without.covariance @ jac[0].T
    expected = np.sqrt(deleted @ np.linalg.solve(cov, deleted) / 3)
    assert result.normalised[i] == pytest.approx(expected, rel=1e-3)


def test_the_identify_command_lists_and_drops_outliers(thirty_poses, tmp_path, capsys):
    scenario, _, planted = thirty_poses
    path = tmp_path / "measurements.csv"
    planted.to_csv(path, index=False)
    out = tmp_path / "identified.csv"
    argv = ["--measurements", str(path), "--scenario", "geometric", "--out", str(out)]
    assert identify_command.main(argv + ["--accept-residuals"]) == 0
    printed = capsys.readouterr().out
    assert "outliers (normalised residual above 3" in printed and "row    17  smr" in printed
    assert "solver: Levenberg-Marquardt, stopped on the step tolerance" in printed
    assert identify_command.main(argv + ["--drop-outliers", "1"]) == 0
    printed = capsys.readouterr().out
    assert "dropped 1 outlier(s) and refitted without them: row 17 (smr," in printed
    assert "identified 9 parameters of 'geometric' from 29 measurements" in printed
    assert identify_command.main(argv + ["--outlier-threshold", "-1"]) == 2
    assert "outlier threshold must be a finite" in capsys.readouterr().err


# -- the covariance scaled by σ̂ ------------------------------------------------------------------

def test_scaled_standard_errors_match_the_spread_of_estimates_when_the_noise_is_seven_sigma():
    scenario = resolve("geometric", load_robot(KR270_MJCF))
    stated, true_sigma, trials = 0.03, 7 * 0.03, 60
    plan = best_random_plan(scenario, 20, np.random.default_rng(9), draws=5)
    truth = SimulatedRobot(TrueRobot.draw(np.random.default_rng(10), scenario.truth, scenario.robot),
                           scenario.robot)
    clean = LaserTracker(0.0).measure(truth, plan, np.random.default_rng(0))
    rng = np.random.default_rng(11)
    estimates, scaled_var, stated_var, factors = [], [], [], []
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", PlausibilityWarning)
        for _ in range(trials):
            noisy = clean.copy()
            noisy[list(POSITION_COLUMNS)] += rng.normal(0.0, true_sigma, (len(clean), 3))
            scaled = identify(noisy, scenario, sigma_mm=stated, accept_residuals=True)
            assert scaled.covariance_basis == "scaled"
            estimates.append(scaled.estimate)
            scaled_var.append(scaled.std**2)
            stated_var.append(np.diag(scaled.covariance) / scaled.covariance_scale**2)
            factors.append(scaled.covariance_scale)
    spread = np.var(estimates, axis=0, ddof=1)
    p = len(spread)
    low, high = (stats.chi2.ppf(q, trials - 1) / (trials - 1) for q in (0.0005 / p, 1 - 0.0005 / p))
    ratio = spread / np.mean(scaled_var, axis=0)
    assert np.all((low < ratio) & (ratio < high)), (ratio, low, high)
    assert np.mean(factors) == pytest.approx(7.0, rel=0.1)
    unscaled = np.sqrt(spread / np.mean(stated_var, axis=0))  # how much too small the stated are
    assert np.all((5.0 < unscaled) & (unscaled < 9.5)), unscaled


def test_identified_csv_records_the_covariance_and_predict_reads_it(thirty_poses, tmp_path,
                                                                     capsys):
    scenario, _, planted = thirty_poses
    path = tmp_path / "measurements.csv"
    planted.drop(columns="frame", errors="ignore").to_csv(path, index=False)
    out = tmp_path / "identified.csv"
    argv = ["--measurements", str(path), "--scenario", "geometric", "--out", str(out)]
    assert identify_command.main(argv + ["--accept-residuals"]) == 0
    printed = capsys.readouterr().out
    model = read_identified_model(out)
    assert model.covariance == "scaled" and model.covariance_scale > 3
    assert f"std x {model.covariance_scale:.4g} (sigma-hat/sigma)" in printed
    text = out.read_text(encoding="utf-8")
    assert "setting,covariance,scaled,,," in text and "setting,covariance_scale," in text
    with pytest.warns(PlausibilityWarning):
        result = identify(path, scenario, accept_residuals=True)
    np.testing.assert_allclose(model.std, result.std, rtol=1e-12)
    poses = tmp_path / "poses.csv"
    planted[[c for c in planted.columns if c.startswith("q")]].to_csv(poses, index=False)
    assert predict_command.main(["--identified", str(out), "--poses", str(poses), "--out",
                                 str(tmp_path / "p.csv")]) == 0
    assert "scaled by sigma-hat" in capsys.readouterr().out
    assert identify_command.main(argv + ["--accept-residuals", "--covariance", "stated"]) == 0
    capsys.readouterr()
    assert read_identified_model(out).covariance == "stated"
    # a file written before the setting existed reads as the stated sigma
    old = "\n".join(line for line in out.read_text(encoding="utf-8").splitlines()
                    if not line.startswith("setting,covariance")) + "\n"
    out.write_text(old, encoding="utf-8")
    assert read_identified_model(out).covariance == "stated"
    assert predict_command.main(["--identified", str(out), "--poses", str(poses), "--out",
                                 str(tmp_path / "p.csv")]) == 0
    assert "stated sigma" in capsys.readouterr().out


def test_a_model_round_trips_its_covariance_setting(thirty_poses, tmp_path):
    scenario, clean, _ = thirty_poses
    result = identify(clean, scenario, covariance="scaled")
    model = IdentifiedModel.of(result, scenario)
    path = Path(tmp_path) / "identified.csv"
    write_identified_model(path, model)
    back = read_identified_model(path)
    assert back.covariance == "scaled" and back.covariance_scale == result.covariance_scale
    np.testing.assert_array_equal(back.std, result.std)
    np.testing.assert_allclose(result.std / identify(clean, scenario).std,
                               result.covariance_scale, rtol=1e-12)
