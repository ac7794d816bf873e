"""Monte-Carlo validation: the predicted ρ0 lies in the empirical 95 % interval, reproducibly.

The plans are fixed and seeded: the best ρ0 of 300 feasible random plans (a single random plan
of 3 experiments for 9 parameters can be so badly conditioned that the linearisation behind eq. 14
no longer holds, which is a property of that plan, not of the criterion).
"""

from __future__ import annotations

import numpy as np
import pytest
from kr270 import on_kr270
from scipy import stats

from testbed.errors import InputError
from testbed.planning.random_plans import best_random_plan
from testbed.truth.laser_tracker import LaserTracker
from testbed.truth.simulated_robot import SimulatedRobot
from testbed.truth.true_robot import TrueRobot
from testbed.validation.monte_carlo import MonteCarloValidation, validate_plan
from testbed.validation.rms_interval import rms_confidence_interval

PLAN_SEED, TRUTH_SEED, NOISE_SEED = 2026, 7, 11


def _setup(name, m):
    scenario = on_kr270(name)
    plan = best_random_plan(scenario, m, np.random.default_rng(PLAN_SEED))
    truth = TrueRobot.draw(np.random.default_rng(TRUTH_SEED), scenario.truth, scenario.robot)
    return scenario, plan, SimulatedRobot(truth, scenario.robot)


@pytest.mark.parametrize("name, m", [("geometric", 12), ("elastostatic", 12), ("combined", 12),
                                     ("geometric", 3), ("geometric", 4), ("geometric", 6)])
def test_predicted_rho0_lies_in_the_empirical_interval_of_its_trials(name, m):
    # 400 trials: a 95 % interval at most about +-7 % around the empirical rho0 (+-4 % for the
    # campaign's 1,000); the prediction must lie inside whatever the count, fewer only widen it
    scenario, plan, simulated = _setup(name, m)
    result = validate_plan(plan, scenario, simulated, LaserTracker(scenario.sigma_mm),
                           trials=400, seed=NOISE_SEED)
    assert result.trials == 400 and len(result.frame) == 400
    assert result.ci_low_mm < result.empirical_rho0_mm < result.ci_high_mm
    assert result.predicted_inside, result.summary()
    # calibration is worth it: the nominal model is off by a millimetre or more
    assert result.uncalibrated_error_mm > 20 * result.empirical_rho0_mm


def test_trials_do_not_depend_on_order_or_chunking():
    scenario, plan, simulated = _setup("combined", 12)
    validation = MonteCarloValidation.prepare(plan, scenario, simulated, LaserTracker(0.03), 5)
    whole = validation.run_trials(range(6)).set_index("trial")
    part = validation.run_trials([4, 1, 2]).set_index("trial")
    np.testing.assert_allclose(part.to_numpy(), whole.loc[[4, 1, 2]].to_numpy(), rtol=1e-10,
                               atol=1e-15)
    combined = validation.summarise([validation.run_trials([3, 5, 0]),
                                     validation.run_trials([1, 2, 4])])
    np.testing.assert_allclose(combined.frame.drop(columns="trial").to_numpy(),
                               whole.to_numpy(), rtol=1e-10, atol=1e-15)
    with pytest.raises(InputError, match="overlap"):
        validation.summarise([validation.run_trials([0, 1]), validation.run_trials([1])])


def test_trial_noise_is_the_ith_child_of_the_seed():
    scenario, plan, simulated = _setup("geometric", 4)
    validation = MonteCarloValidation.prepare(plan, scenario, simulated, LaserTracker(0.03), 42)
    children = np.random.SeedSequence(42).spawn(10)
    for i in (0, 3, 9):
        np.testing.assert_array_equal(validation.trial_rng(i).standard_normal(5),
                                      np.random.default_rng(children[i]).standard_normal(5))


def test_same_seed_same_numbers_other_seed_other_numbers():
    scenario, plan, simulated = _setup("geometric", 6)
    tracker = LaserTracker(0.03)
    a = validate_plan(plan, scenario, simulated, tracker, trials=20, seed=1, chunk=7)
    b = validate_plan(plan, scenario, simulated, tracker, trials=20, seed=1, chunk=20)
    c = validate_plan(plan, scenario, simulated, tracker, trials=20, seed=2)
    np.testing.assert_allclose(a.frame.to_numpy(), b.frame.to_numpy(), rtol=1e-10, atol=1e-15)
    assert a.empirical_rho0_mm != c.empirical_rho0_mm


@pytest.mark.parametrize("name", ["geometric", "combined"])
def test_noise_free_trials_compensate_the_test_pose_exactly(name):
    scenario, plan, simulated = _setup(name, 12)
    validation = MonteCarloValidation.prepare(plan, scenario, simulated, LaserTracker(0.0), 0)
    assert validation.run_trials(range(3))["err_mm"].max() < 1e-8
    assert validation.uncalibrated_error_mm > 0.1


def test_error_before_calibration_is_the_nominal_model_against_the_truth(chain):
    from testbed.pose_set import PoseSet
    from testbed.robot.wrench import Wrench

    scenario, plan, simulated = _setup("elastostatic", 12)
    validation = MonteCarloValidation.prepare(plan, scenario, simulated, LaserTracker(0.03), 0)
    q0 = scenario.test_pose_rad[None]
    truth = simulated.smr_positions_mm(PoseSet(q0, Wrench.vertical([1000.0])))
    expected = np.linalg.norm(truth[0] - chain.position(q0)[0])
    np.testing.assert_allclose(validation.uncalibrated_error_mm, expected, rtol=1e-12)
    assert expected > 0.5  # the 1000 N test load deflects the nominal geometry by about a mm


def test_rms_interval_covers_95_percent_for_anisotropic_gaussian_errors():
    rng = np.random.default_rng(3)
    std = np.array([1.0, 0.5, 0.1])
    rho = np.sqrt(np.sum(std**2))
    covered = 0
    replications = 2000
    errors = np.linalg.norm(rng.normal(size=(replications, 100, 3)) * std, axis=-1)
    for sample in errors:
        _, low, high = rms_confidence_interval(sample)
        covered += low <= rho <= high
    # binomial standard error of the coverage: 0.5 %; allow three of them
    assert abs(covered / replications - 0.95) < 0.015


def test_rms_interval_is_the_chi_square_interval_for_isotropic_errors():
    errors = np.linalg.norm(np.random.default_rng(4).normal(size=(20000, 3)), axis=-1)
    rms, low, high = rms_confidence_interval(errors)
    n = 3 * errors.size  # ν = 3 per trial for an isotropic Gaussian error
    exact_low = np.sqrt(n * rms**2 / stats.chi2.ppf(0.975, n))
    exact_high = np.sqrt(n * rms**2 / stats.chi2.ppf(0.025, n))
    np.testing.assert_allclose([low, high], [exact_low, exact_high], rtol=2e-3)


def test_too_few_trials_are_refused():
    scenario, plan, simulated = _setup("geometric", 4)
    with pytest.raises(InputError, match="at least 2 trials"):
        validate_plan(plan, scenario, simulated, LaserTracker(0.03), trials=1)


def test_trials_that_stop_at_the_edge_of_the_statics_name_the_compliances_they_reached():
    """A Monte-Carlo whose fits stopped where the weighed model's joint statics fail says so (the
    elastostatic rho0 plan with gravity modelled: k6 seen 400 times too weakly), not that the plan
    is poorly conditioned; other failures still say that."""
    from types import SimpleNamespace

    from testbed.resolution import resolve
    from testbed.robot.robot_model import load_robot
    from testbed.validation.monte_carlo import MonteCarloValidation

    parameters = resolve("elastostatic", load_robot()).parameters
    validation = SimpleNamespace(conditioning=10.0, model=SimpleNamespace(parameters=parameters))
    estimate = np.zeros((3, len(parameters)))
    estimate[1, parameters.names.index("k6")] = -7.3e-3
    core = SimpleNamespace(converged=np.array([True, False, False]),
                           stop_reason=np.array(["step", "statics", "iterations"]),
                           estimate=estimate)
    text = MonteCarloValidation._failure(validation, np.array([4, 5, 6]), core)
    assert "did not converge in 2 of 3 trial(s) [5, 6] (stops: 1 statics, 1 iterations" in text
    assert "trial 5's fit reached compliances" in text and "k6 = -0.0073 rad/(N*m)" in text
    core.stop_reason = np.array(["step", "iterations", "damping"])
    assert "too poorly conditioned for the noise" in MonteCarloValidation._failure(
        validation, np.array([4, 5, 6]), core)
