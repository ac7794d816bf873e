"""Monte-Carlo validation of a plan: is the predicted ρ0 (Wu et al. eq. 14) the error a robot really has?

Exactly as docs/scenarios.md defines it. The truth's SMR positions at the plan's experiments and at the
test pose (under the scenario's test wrench w0) are simulated once, in MuJoCo. One trial then

1. draws fresh tracker noise on every measurement of the plan (``tracker.observe``),
2. identifies the parameters from those measurements alone (damped Gauss–Newton on the nominal model),
3. predicts the SMR at the test pose under w0 with the compensated model, and records the error
   against the truth there.

In a real cell (``[tracker] frame = "tracker"``) the tracker reports in its own frame and the
estimator identifies the base frame's placement with the robot: the error that counts is then the
compensated model's SMR at the test pose against the truth's, both as the tracker sees them (the
robot's accuracy in its base frame located by the identified registration, which is where a user
of the calibration sends it), written along the base frame's axes. The merged combinations (the
base's z with d1 and the like, docs/cell.md) are then exactly what the error needs, where a
comparison in the true base frame would charge the calibration with what no measurement can see.

The empirical ρ0 is the root mean square of that error's length over the N trials. Trial i draws its
noise from ``np.random.SeedSequence(seed).spawn(N)[i]`` (built directly from its spawn key, so any
subset of trials, in any order or chunking, gives the same numbers): a campaign can run the trials
in chunks, resume, or spread them over workers, and :meth:`MonteCarloValidation.summarise` combines
the chunks' tables.
The confidence interval of the empirical ρ0: :func:`testbed.validation.rms_interval.rms_confidence_interval`.
"""

from __future__ import annotations

import time
from dataclasses import dataclass

import numpy as np
import pandas as pd

from testbed.criteria.rho0 import rho0_mm
from testbed.errors import ConvergenceError, InputError
from testbed.estimator.arm_weight import ArmWeight
from testbed.estimator.estimator_model import EstimatorModel
from testbed.estimator.gauss_newton import XTOL, levenberg_marquardt
from testbed.estimator.information import MAX_CONDITION, check_identifiability
from testbed.estimator.measurement_frame import MeasurementFrame
from testbed.estimator.weighting import criterion_sigma_mm, whiten, whitening_at
from testbed.pose_set import PoseSet
from testbed.robot.wrench import Wrench
from testbed.scenario.scenario_on_robot import ScenarioOnRobot
from testbed.validation.rms_interval import rms_confidence_interval

_ERROR_COLUMNS = ("err_x_mm", "err_y_mm", "err_z_mm")
_DEFAULT_CHUNK = 500  # trials per vectorised identification


@dataclass(frozen=True)
class MonteCarloResult:
    """The outcome of a validation.

    Attributes:
        scenario: The scenario's name.
        trials: Number of trials N.
        predicted_rho0_mm: ρ0 of Wu et al. eq. 14 for the plan at the test pose, in [mm].
        empirical_rho0_mm: RMS over the trials of the compensated model's error there, in [mm].
        ci_low_mm: Lower end of the 95 % confidence interval of the empirical ρ0, in [mm].
        ci_high_mm: Upper end, in [mm].
        ratio: empirical / predicted.
        uncalibrated_error_mm: Error of the nominal model at the test pose, for scale, in [mm].
        conditioning: Condition number of the plan's Jacobi-scaled information matrix.
        frame: One row per trial: ``trial``, ``err_x_mm``, ``err_y_mm``, ``err_z_mm``, ``err_mm``,
            ``iterations``, ``rms_residual_mm`` and the estimates ``est_<parameter>``.
        time_s: Wall time of the trials (without the one-off simulation of the truth), in [s].
    """

    scenario: str
    trials: int
    predicted_rho0_mm: float
    empirical_rho0_mm: float
    ci_low_mm: float
    ci_high_mm: float
    ratio: float
    uncalibrated_error_mm: float
    conditioning: float
    frame: pd.DataFrame
    time_s: float

    @property
    def predicted_inside(self) -> bool:
        """Whether the prediction lies in the empirical 95 % interval."""
        return self.ci_low_mm <= self.predicted_rho0_mm <= self.ci_high_mm

    def summary(self) -> str:
        return (
            f"rho0 predicted  {self.predicted_rho0_mm:.5f} mm\n"
            f"rho0 empirical  {self.empirical_rho0_mm:.5f} mm  (95 % CI {self.ci_low_mm:.5f} … "
            f"{self.ci_high_mm:.5f} mm, {self.trials} trials)\n"
            f"ratio           {self.ratio:.4f}  (empirical / predicted)\n"
            f"before calibration {self.uncalibrated_error_mm:.4f} mm at the test pose; "
            f"conditioning {self.conditioning:.3g}"
        )


@dataclass(frozen=True)
class MonteCarloValidation:
    """A validation set up once (truth simulated, prediction made); trials run on demand.

    Build it with :meth:`prepare`. Attributes hold the estimator's model, the plan, the noise-free
    truth at the plan (m, 3) and at the test pose (3,) [mm], and the headline constants.
    """

    scenario: ScenarioOnRobot
    model: EstimatorModel
    experiments: PoseSet
    test: PoseSet
    tracker: object
    seed: np.random.SeedSequence
    truth_plan_mm: np.ndarray
    truth_test_mm: np.ndarray
    predicted_rho0_mm: float
    uncalibrated_error_mm: float
    conditioning: float
    xtol: float = XTOL
    weighted_plan_b: np.ndarray | None = None  # W B of the plan at nominal (B for isotropic noise)

    @classmethod
    def prepare(cls, experiments: PoseSet, scenario: ScenarioOnRobot, simulated_robot,
                tracker, seed: int | np.random.SeedSequence,
                max_condition: float = MAX_CONDITION) -> MonteCarloValidation:
        """Check the plan, predict ρ0 and simulate the truth once.

        Args:
            experiments: The plan.
            scenario: Its scenario resolved on the nominal robot (parameters, test pose and
                wrench, frame, arm weight).
            simulated_robot: The truth, anything with ``smr_positions_mm(experiments)``.
            tracker: Anything with ``sigma_mm``, ``noise`` (its error model),
                ``observe(true_positions_mm, rng)`` and ``in_own_frame(positions_mm)``
                (a :class:`~testbed.truth.laser_tracker.LaserTracker`).
            seed: Root of the trials' noise streams.
            max_condition: Largest accepted conditioning of the plan.

        Raises:
            IdentifiabilityError: the plan cannot identify the scenario's parameters.
        """
        robot = scenario.robot
        frame = MeasurementFrame.of(scenario.tracker)
        model = EstimatorModel.nominal(scenario.parameters, robot, frame=frame,
                                       weight=ArmWeight.of(scenario.model, robot))
        test_wrench = scenario.test_wrench
        test = PoseSet(scenario.test_pose_rad[None], Wrench(
            test_wrench.force_N[None], test_wrench.moment_Nm[None]))
        zero = np.zeros(len(model.parameters))
        nominal_plan, plan_b = model.predict_with_jacobian(zero, experiments.q_rad,
                                                           experiments.wrench, experiments.target)
        nominal_test, test_b = model.predict_with_jacobian(zero, test.q_rad, test.wrench)
        weighted_b = whiten(plan_b, whitening_at(tracker.noise, frame.beam_mm(nominal_plan)))
        conditioning = check_identifiability(weighted_b, model.parameters, max_condition)
        predicted = float(rho0_mm(weighted_b, test_b, criterion_sigma_mm(tracker.noise)))
        truth_plan = np.asarray(simulated_robot.smr_positions_mm(experiments), dtype=float)
        truth_test = tracker.in_own_frame(
            np.asarray(simulated_robot.smr_positions_mm(test), dtype=float)[0])
        if not isinstance(seed, np.random.SeedSequence):
            seed = np.random.SeedSequence(seed)
        return cls(scenario, model, experiments, test, tracker, seed, truth_plan, truth_test,
                   predicted, float(np.linalg.norm(nominal_test[0] - truth_test)), conditioning,
                   weighted_plan_b=weighted_b)

    def trial_rng(self, index: int) -> np.random.Generator:
        """The noise stream of trial ``index``: ``SeedSequence(seed).spawn(N)[index]`` for any N."""
        child = np.random.SeedSequence(self.seed.entropy,
                                       spawn_key=(*self.seed.spawn_key, int(index)))
        return np.random.default_rng(child)

    def _failure(self, indices: np.ndarray, core) -> str:
        """What the trials that did not converge say, by their stop reason: a fit that reached the
        edge of the statics' region names its compliances there (the plan sees them too weakly),
        any other says the plan is too poorly conditioned for the noise."""
        failed = ~core.converged
        reasons = core.stop_reason[failed]
        counts = ", ".join(f"{(reasons == r).sum()} {r}" for r in dict.fromkeys(reasons))
        head = (f"identification did not converge in {failed.sum()} of {len(indices)} trial(s) "
                f"{indices[failed][:10].tolist()} (stops: {counts}; conditioning "
                f"{self.conditioning:.3g})")
        statics = np.flatnonzero(failed & (core.stop_reason == "statics"))
        if statics.size:
            specs = self.model.parameters.specs
            reached = "; ".join(f"{spec.name} = {core.estimate[statics[0], k]:.3g} rad/(N*m)"
                                for k, spec in enumerate(specs) if spec.kind == "compliance")
            return (f"{head}: trial {indices[statics[0]]}'s fit reached compliances where the "
                    f"model's joint statics no longer converge ({reached}); the plan sees some of "
                    f"them too weakly to hold them near any joint's value: add loads or poses that "
                    f"turn those joints, or identify fewer compliances")
        return (f"{head}: the plan is too poorly conditioned for the noise; choose a better plan "
                f"or more experiments")

    def run_trials(self, indices) -> pd.DataFrame:
        """Run the given trials in one vectorised identification; one row per trial.

        Raises:
            ConvergenceError: naming the trials whose identification did not converge.
        """
        indices = np.asarray(indices, dtype=int).reshape(-1)
        if indices.size == 0 or np.any(indices < 0):
            raise InputError("trial indices must be a non-empty list of non-negative integers")
        measured = np.stack([self.tracker.observe(self.truth_plan_mm, self.trial_rng(i))
                             for i in indices])
        weights = whitening_at(self.tracker.noise, self.model.frame.beam_mm(measured))
        core = levenberg_marquardt(self.model, self.experiments, measured, self.xtol, weights=weights)
        if not np.all(core.converged):
            raise ConvergenceError(self._failure(indices, core))
        predicted = self.model.predict_mm(core.estimate[:, None, :], self.test.q_rad,
                                          self.test.wrench)[:, 0]
        err = predicted - self.truth_test_mm
        if not self.model.frame.is_base:  # the tracker frame's error along the base frame's axes
            err = err @ self.model.frame.rotation.T
        frame = pd.DataFrame({"trial": indices})
        for column, values in zip(_ERROR_COLUMNS, err.T, strict=True):
            frame[column] = values
        frame["err_mm"] = np.linalg.norm(err, axis=-1)
        frame["iterations"] = core.iterations
        frame["rms_residual_mm"] = np.sqrt(np.mean(core.residuals_mm**2, axis=(-1, -2)))
        for name, values in zip(self.model.parameters.names, core.estimate.T, strict=True):
            frame[f"est_{name}"] = values
        return frame

    def summarise(self, frames, time_s: float = float("nan")) -> MonteCarloResult:
        """Combine the tables of one or more chunks of trials into the result.

        Raises:
            InputError: a trial appears twice.
        """
        frame = pd.concat(list(frames), ignore_index=True).sort_values("trial")
        frame = frame.reset_index(drop=True)
        if frame["trial"].duplicated().any():
            raise InputError("the chunks overlap: a trial index appears twice; run each once")
        empirical, low, high = rms_confidence_interval(frame["err_mm"].to_numpy())
        predicted = self.predicted_rho0_mm
        return MonteCarloResult(
            scenario=self.scenario.name, trials=len(frame), predicted_rho0_mm=predicted,
            empirical_rho0_mm=empirical, ci_low_mm=low, ci_high_mm=high,
            ratio=empirical / predicted if predicted > 0 else float("nan"),
            uncalibrated_error_mm=self.uncalibrated_error_mm, conditioning=self.conditioning,
            frame=frame, time_s=time_s,
        )


def check_validation_sigma(sigma_mm: float) -> None:
    """Refuse a tracker σ that makes the validation meaningless: 0 (every trial identifies the
    truth exactly, ρ0 = 0 and the ratio is 0/0), infinite or NaN.

    Raises:
        InputError: naming σ and what to give instead.
    """
    if not np.isfinite(sigma_mm) or sigma_mm < 0:
        raise InputError(f"tracker sigma_mm must be finite and >= 0 [mm], got {sigma_mm}: a "
                         f"Monte-Carlo validation needs sigma > 0 and finite; give your "
                         f"tracker's sigma (e.g. 0.03 mm)")
    if sigma_mm == 0:
        raise InputError(
            f"a Monte-Carlo validation needs the tracker's noise sigma > 0 and finite, got "
            f"{sigma_mm} mm: with sigma = 0 every trial identifies the truth exactly and the "
            f"predicted and empirical rho0 are both 0; give your tracker's sigma (e.g. 0.03 mm)"
        )


def validate_plan(experiments: PoseSet, scenario: ScenarioOnRobot, simulated_robot, tracker,
                  trials: int = 1000, seed: int | np.random.SeedSequence = 0,
                  chunk: int = _DEFAULT_CHUNK,
                  max_condition: float = MAX_CONDITION) -> MonteCarloResult:
    """Validate a plan's predicted ρ0 by N Monte-Carlo trials against the simulated truth.

    Args:
        experiments: The plan.
        scenario: The scenario resolved on the nominal robot.
        simulated_robot: The truth (a :class:`~testbed.truth.simulated_robot.SimulatedRobot`).
        tracker: The tracker whose noise each trial draws
            (a :class:`~testbed.truth.laser_tracker.LaserTracker`).
        trials: Number of trials N.
        seed: Root of the trials' noise streams.
        chunk: Trials per vectorised identification (memory vs speed; results do not depend on it).

    Raises:
        InputError: fewer than 2 trials, a bad chunk, or a tracker σ of 0, ∞ or NaN
            (:func:`check_validation_sigma`; the trials themselves, through
            :meth:`MonteCarloValidation.prepare`, also run noise-free).
        IdentifiabilityError: the plan cannot identify the scenario's parameters.
    """
    check_validation_sigma(tracker.sigma_mm)
    if trials < 2:
        raise InputError(f"a Monte-Carlo validation needs at least 2 trials, got {trials}")
    if chunk < 1:
        raise InputError(f"chunk must be a positive number of trials, got {chunk}")
    validation = MonteCarloValidation.prepare(experiments, scenario, simulated_robot, tracker,
                                              seed, max_condition)
    start = time.perf_counter()
    frames = [validation.run_trials(np.arange(s, min(s + chunk, trials)))
              for s in range(0, trials, chunk)]
    return validation.summarise(frames, time.perf_counter() - start)
