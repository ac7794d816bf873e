"""``python -m testbed.bench compensation``: where the true robot lands at compensated commands.

For each of ``--truths`` robots drawn like the scenario's truth (``cell``: the weighed arm, the
tracker's frame and its misplacement; ``combined``: the base frame), measured at 40 random poses
(vertical loads up to the rating) with the tracker's noise and identified, the nominal joint targets
of ``--targets`` random configurations 10° inside the limits (vertical loads up to 1000 N) are
compensated (:mod:`testbed.estimator.compensation`) and the truth is driven at the commands, read
noise-free by its tracker. Printed per truth: the RMS of (landed − target), the RMS the identified
covariance predicts, sqrt(mean trace(J Σ Jᵀ)), and the 99 % interval of one realisation's RMS
(the errors share one parameter error X − X̂ ~ N(0, Σ), so RMS² is a weighted sum of χ²₁ with the
eigenvalues of Σ^½ (Σ_i J_iᵀ J_i / N) Σ^½ as weights, drawn 200,000 times), and the RMS at the
nominal commands; then how many RMS fell inside their interval, the mean of RMS² over its
predicted mean with the standard error that the predicted distributions give it (each ratio has
the variance 2 Σ μ² / (Σ μ)², μ the weights: a few dominate, so the ratio is skewed), and the mean
of each RMS's quantile in its predicted distribution (0.5 ± 0.29/√truths when the covariance is
right). Targets the compensation does not reach are counted and left out.
"""

from __future__ import annotations

import argparse

from testbed.cli.common import non_negative_int, positive_int

_PLAN_POSES = 40
_MARGIN_DEG = 10.0
_TARGET_FORCE_N = 1000.0
_TAIL = 0.005
_DRAWS = 200_000


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m testbed.bench compensation")
    parser.add_argument("--scenario", choices=("cell", "combined"), default="cell")
    parser.add_argument("--truths", type=positive_int, default=20, help="robots drawn")
    parser.add_argument("--targets", type=positive_int, default=1000, help="targets per robot")
    parser.add_argument("--seed", type=non_negative_int, default=0)
    args = parser.parse_args(argv)

    import numpy as np

    from testbed.resolution import resolve
    from testbed.robot.robot_model import KR270_MJCF, load_robot

    robot = load_robot(KR270_MJCF)
    scenario = resolve(args.scenario, robot)
    inside, ratios, variances, quantiles, farther, missed = 0, [], [], [], [], 0
    print(f"compensated commands on {args.truths} {args.scenario} truths, {args.targets} joint "
          f"targets each (RMS in mm)")
    for truth in range(args.truths):
        rng = np.random.default_rng([args.seed, truth])
        rms, predicted, spread, quantile, low, high, nominal, unreached = _one_truth(
            robot, scenario, args.targets, rng)
        inside += bool(low < rms < high)
        ratios.append(rms**2 / predicted**2)
        variances.append(spread)
        quantiles.append(quantile)
        farther.append(nominal / rms)
        missed += unreached
        print(f"  truth {truth:2d}: RMS {rms:.4g}, predicted {predicted:.4g}, 99 % interval "
              f"[{low:.4g}, {high:.4g}]; nominal commands {nominal:.4g} ({nominal / rms:.0f} x); "
              f"{unreached} not reached")
    ratios = np.array(ratios)
    error = np.sqrt(np.sum(variances)) / len(ratios)
    print(f"inside the interval {inside} of {args.truths}; mean RMS^2 / predicted^2 "
          f"{ratios.mean():.3f} +- {error:.3f} (predicted se); mean quantile "
          f"{np.mean(quantiles):.3f} +- {0.2887 / np.sqrt(len(quantiles)):.3f}; nominal / "
          f"compensated RMS median "
          f"{np.median(farther):.0f}, least {np.min(farther):.0f}; {missed} of "
          f"{args.truths * args.targets} targets not reached")
    return 0


def _one_truth(robot, scenario, targets: int, rng):
    """One truth drawn, identified and driven: (RMS, predicted RMS, the predicted variance of
    RMS² over its mean, RMS's quantile, interval low, high, nominal RMS, targets not reached)."""
    import numpy as np

    from testbed.estimator.compensation import JointModel, compensate, landing_prediction
    from testbed.estimator.identification import identify
    from testbed.estimator.identified_model import IdentifiedModel
    from testbed.pose_set import PoseSet
    from testbed.robot.wrench import Wrench
    from testbed.truth.laser_tracker import LaserTracker
    from testbed.truth.simulated_robot import SimulatedRobot
    from testbed.truth.true_robot import TrueRobot

    truth = TrueRobot.draw(rng, scenario.truth, robot, scenario.tracker)
    simulated = SimulatedRobot.with_cell_loads(truth, robot)
    tracker = LaserTracker.for_scenario(scenario, truth.tracker)
    plan = PoseSet(robot.random_configurations(rng, _PLAN_POSES),
                   Wrench.vertical(-rng.uniform(0.0, robot.rated_force_N, _PLAN_POSES)))
    model = IdentifiedModel.of(identify(tracker.measure(simulated, plan, rng), scenario),
                               scenario, plan)
    joints = JointModel(model, model.frame_name)
    margin = np.deg2rad(_MARGIN_DEG)
    nominal = PoseSet(rng.uniform(robot.lower_rad + margin, robot.upper_rad - margin,
                                  (targets, robot.n_joints)),
                      Wrench.vertical(-rng.uniform(0.0, _TARGET_FORCE_N, targets)))
    aimed = joints.nominal(nominal)
    solution = compensate(joints, aimed, nominal)
    kept = solution.reached
    nominal, aimed = nominal.rows(kept), aimed[kept]
    driven = PoseSet(solution.q_rad[kept], nominal.wrench)

    def rms_of(experiments):
        landed = tracker.in_own_frame(simulated.smr_positions_mm(experiments))
        return float(np.sqrt(np.mean(np.sum((landed - aimed) ** 2, axis=1))))

    predicted = landing_prediction(model, driven, 1 - 2 * _TAIL, _DRAWS)
    rms = rms_of(driven)
    return (rms, predicted.rms_mm, predicted.relative_variance, predicted.quantile_of(rms),
            predicted.low_mm, predicted.high_mm, rms_of(nominal), int((~kept).sum()))
