"""Identification of the model parameters from SMR measurements (Wu et al. eq. 10, 11).

Two estimators, both from the nominal pinocchio-derived model only:

- ``"linear"``: one least-squares step of Wu et al. eq. 10 at the nominal model,
  ΔX = (Σ BᵢᵀBᵢ)⁻¹ Σ Bᵢᵀ Δpᵢ with Δpᵢ the measured minus the nominal rigid SMR position; it carries
  the bias of the linearisation (second order in the deviations).
- ``"iterated"`` (default): Gauss–Newton on the full nonlinear model of
  :mod:`testbed.estimator.estimator_model` from nominal, with its exact Jacobian (B of the current estimate,
  corrected for the joint springs), columns scaled to unit RMS so that mm, rad and rad/(N*m) solve
  alike. It stops when the scaled step is below ``xtol (xtol + ‖z‖)``. This is the least-squares
  estimate of the nonlinear model: without noise it is the truth.

The iteration is Gauss–Newton damped by Levenberg–Marquardt
(:func:`testbed.estimator.gauss_newton.levenberg_marquardt`, the batched core the Monte-Carlo
validation uses too); the result reports its iterations, final damping, why it stopped and its cost.

The covariance is Wu et al. eq. 11, σ² (Σ BᵢᵀBᵢ)⁻¹ with B at the estimate and σ the tracker's noise
(``covariance="stated"``). When the residuals exceed that noise (unmodelled errors of a real robot),
``covariance="scaled"`` multiplies it by χ²/dof = Σ‖Wᵢrᵢ‖²/σ² / (3m − p), (σ̂/σ)² for the isotropic
model: the covariance of a fit whose errors are the residuals' size, independent and alike, as
their variance estimated from the residuals themselves; every standard error follows from it, and
the result says which it used (``covariance_basis``, ``covariance_scale``).

Each measurement's normalised residual (:mod:`~testbed.estimator.outliers`) flags outliers;
``drop_outliers=K`` removes up to K of them, the largest first, refitting after each.

The parameter set (a minimal set found on random poses) is checked on the measured poses
themselves before any fit (:func:`~testbed.estimator.minimal_set.seen_at_poses`): a parameter the
measurements cannot tell from others is named with what it merges into, and either refused with
the poses that would show it (``unseen="refuse"``, the default) or merged (``unseen="merge"``:
held at nominal, the result's ``merged_at_poses`` and ``combinations_at_poses`` say into what),
so that the solver never meets a direction the data cannot see.
"""

from __future__ import annotations

import dataclasses
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pandas as pd

from testbed.errors import ConvergenceError, IdentifiabilityError, InputError
from testbed.estimator.arm_weight import ArmWeight
from testbed.estimator.estimator_model import EstimatorModel
from testbed.estimator.gauss_newton import MAX_ITERATIONS, XTOL, levenberg_marquardt
from testbed.estimator.information import (
    MAX_CONDITION,
    check_identifiability,
    inverse_information,
    scaled_least_squares_step,
)
from testbed.estimator.measurement_frame import MeasurementFrame, check_measurement_frame
from testbed.estimator.minimal_set import seen_at_poses, unseen_at_poses_message
from testbed.estimator.outliers import (
    OUTLIER_THRESHOLD,
    Outlier,
    check_outlier_options,
    normalised_residuals,
    target_names,
)
from testbed.estimator.plausibility import (
    check_compliances,
    check_loads_match,
    check_positions,
    check_residuals,
)
from testbed.estimator.weighting import criterion_sigma_mm, describe, whiten, whitening_at
from testbed.pose_set import PoseSet, read_measurements
from testbed.robot.parameters import Deviation, ParameterSet
from testbed.robot.robot_model import RobotModel
from testbed.scenario import DEFAULT_SIGMA_MM, SCENARIOS
from testbed.scenario.scenario_on_robot import ScenarioOnRobot
from testbed.scenario.tracker import TrackerNoise

_METHODS = ("iterated", "linear")
COVARIANCES = ("stated", "scaled")
UNSEEN = ("refuse", "merge")  # what identify does with a parameter the measured poses cannot see


@dataclass(frozen=True)
class IdentificationResult:
    """An estimate of the parameters and how good it is.

    Attributes:
        parameters: The identified parameters, in the order of every vector below.
        estimate: X̂, shape (p,): lengths [mm], offsets [rad], compliances [rad/(N*m)].
        covariance: (Σ Bᵢᵀ Σᵢ⁻¹ Bᵢ)⁻¹ at the estimate, shape (p, p), in the units above: σ² (Σ BᵢᵀBᵢ)⁻¹
            (Wu et al. eq. 11) for the isotropic model; times ``covariance_scale``² when scaled.
        sigma_mm: The σ of the covariance (the tracker's noise), in [mm]; nan for the
            range-dependent model (``noise`` says which).
        sigma_hat_mm: √(Σ‖rᵢ‖² / (3m − p)), the noise the residuals suggest (nan if 3m = p), [mm].
        residuals_mm: Measured minus predicted SMR positions, shape (m, 3), in [mm].
        rms_mm: RMS of the residual coordinates, in [mm].
        iterations: Steps tried by the damped Gauss–Newton, kept or refused (1 for the linear
            estimate).
        converged: Whether the iteration met its tolerance.
        time_s: Wall time of the identification, in [s].
        conditioning: Condition number of the Jacobi-scaled information matrix (scale-free).
        method: ``"iterated"`` or ``"linear"``.
        noise: The tracker's error model the weights and the covariance come from, in words.
        frame: The frame the measurements and the residuals are in.
        chi2_per_dof: Σ‖Wᵢrᵢ‖² / (3m − p), the weighted residuals against their model: about 1
            when the error model explains them ((σ̂/σ)² for the isotropic model).
        damping: Marquardt's λ at the stop, relative to the normal matrix's diagonal (nan for
            the linear estimate).
        stop_reason: Why the iteration stopped: ``"step"`` or ``"gradient"`` tolerance, or
            ``"cost"`` (its round-off floor; :mod:`~testbed.estimator.gauss_newton`);
            ``"linear"`` for the one linear step.
        cost: Σ‖Wᵢrᵢ‖² at the estimate, [mm²] for the isotropic model (dimensionless weighted).
        covariance_basis: ``"stated"`` (the tracker's σ) or ``"scaled"`` (by χ²/dof).
        covariance_scale: The factor on every standard error: 1 when stated, √(χ²/dof)
            (σ̂/σ for the isotropic model) when scaled.
        rows: The fitted measurements' rows in the table, numbered from 1, shape (m,).
        targets: The target each fitted row measures (``"smr"`` without a target column).
        normalised: Each fitted row's normalised residual (:mod:`~testbed.estimator.outliers`),
            shape (m,).
        outlier_threshold: The normalised residual above which a row is an outlier.
        dropped: The outliers removed before the final fit, in the order they were removed.
        merged_at_poses: ``(dropped, into)`` pairs of the parameters the measured poses could not
            tell from others (``unseen="merge"``), held at nominal: ``into`` the kept parameters
            it merged into, joined by " and ", empty when it is not seen at all.
        combinations_at_poses: What each kept parameter they merged into stands for at these
            poses, first order (``{"theta3": "theta3 + 0.0011·a3"}``).
    """

    parameters: ParameterSet
    estimate: np.ndarray
    covariance: np.ndarray
    sigma_mm: float
    sigma_hat_mm: float
    residuals_mm: np.ndarray
    rms_mm: float
    iterations: int
    converged: bool
    time_s: float
    conditioning: float
    method: str
    noise: str = ""
    frame: MeasurementFrame | None = None
    chi2_per_dof: float = float("nan")
    damping: float = float("nan")
    stop_reason: str = ""
    cost: float = float("nan")
    covariance_basis: str = "stated"
    covariance_scale: float = 1.0
    rows: np.ndarray | None = None
    targets: tuple[str, ...] = ()
    normalised: np.ndarray | None = None
    outlier_threshold: float = OUTLIER_THRESHOLD
    dropped: tuple[Outlier, ...] = ()
    merged_at_poses: tuple[tuple[str, str], ...] = ()
    combinations_at_poses: dict[str, str] = dataclasses.field(default_factory=dict)

    @property
    def outliers(self) -> tuple[Outlier, ...]:
        """The fitted rows whose normalised residual exceeds the threshold, the largest first."""
        if self.normalised is None:
            return ()
        order = np.argsort(-self.normalised, kind="stable")
        return tuple(Outlier(int(self.rows[i]), self.targets[i], float(self.normalised[i]))
                     for i in order if self.normalised[i] > self.outlier_threshold)

    @property
    def std(self) -> np.ndarray:
        """Standard errors, shape (p,), in the parameters' units."""
        return np.sqrt(np.diagonal(self.covariance))

    @property
    def deviation(self) -> Deviation:
        return Deviation(self.parameters, self.estimate)

    def to_frame(self) -> pd.DataFrame:
        """One row per parameter: ``parameter, estimate, std, unit``."""
        return pd.DataFrame({
            "parameter": self.parameters.names,
            "estimate": self.estimate,
            "std": self.std,
            "unit": self.parameters.units,
        })


def identify(measurements: pd.DataFrame | str | Path, setting: ScenarioOnRobot | ParameterSet | str,
             method: str = "iterated", sigma_mm: float | None = None,
             robot: RobotModel | None = None, max_condition: float = MAX_CONDITION,
             xtol: float = XTOL, max_iterations: int = MAX_ITERATIONS,
             model: EstimatorModel | None = None, allow_extra: bool = False,
             accept_residuals: bool = False, covariance: str | None = None, drop_outliers: int = 0,
             outlier_threshold: float = OUTLIER_THRESHOLD,
             unseen: str = "refuse") -> IdentificationResult:
    """Identify parameters from measured SMR positions.

    Args:
        measurements: A table (or CSV path) with ``q1_deg … q6_deg``, optionally the load columns,
            ``x_mm y_mm z_mm`` and ``frame``, as the tracker gives it, in the scenario's frame.
        setting: A scenario resolved on the robot (its parameter set, noise, frame and arm
            weight; :func:`testbed.resolution.resolve`), or a parameter set (or selection) of
            ``robot``, identified with isotropic σ in the base frame.
        method: ``"iterated"`` (damped Gauss–Newton on the nonlinear model) or ``"linear"``
            (Wu et al. eq. 10).
        sigma_mm: Tracker noise for the covariance, in [mm]; default the scenario's, else
            ``testbed.scenario.DEFAULT_SIGMA_MM``.
        robot: The robot of a bare parameter set (a resolved scenario carries its own).
        max_condition: Largest accepted condition number of the scaled information matrix.
        xtol: Relative step tolerance of the iteration.
        max_iterations: Iteration limit.
        model: The estimator's model, for another chain or tool than the robot file's; its
            parameter set must be the one asked for. Default: the nominal model of ``robot``.
        allow_extra: Ignore columns of the measurements outside ``measurement_columns(robot)``.
        accept_residuals: Warn (``PlausibilityWarning``) instead of raising ``PlausibilityError``,
            for studies of unmodelled errors.
        covariance: ``"stated"`` (σ of the tracker) or ``"scaled"`` (by χ²/dof, see the module);
            default ``"scaled"`` with ``accept_residuals``, else ``"stated"``.
        drop_outliers: Remove up to this many outliers (normalised residual above
            ``outlier_threshold``), the largest first, refitting after each.
        outlier_threshold: The normalised residual above which a row is an outlier.
        unseen: ``"refuse"`` or ``"merge"`` the parameters the measured poses cannot see.

    Raises:
        InputError: malformed measurements or in another frame, loads the parameters ignore or
            need, positions not in mm (:mod:`~testbed.estimator.plausibility`), an unknown method,
            covariance or ``unseen``, a bad outlier option.
        PlausibilityError: residuals far above σ, or compliances no joint can have.
        IdentifiabilityError: the poses cannot see some combination (named, with the fix).
        ConvergenceError: the iteration did not converge.
    """
    start = time.perf_counter()
    covariance = _checked_options(method, covariance, accept_residuals, unseen,
                                  (drop_outliers, outlier_threshold))
    robot, params, noise, frame, weight = _setting(setting, sigma_mm, robot)
    source = "measurements" if isinstance(measurements, pd.DataFrame) else str(measurements)
    experiments, measured, found = read_measurements(measurements, robot, allow_extra)
    targets = target_names(measurements, len(measured))
    check_measurement_frame(found, frame, source)
    check_loads_match(experiments, params, source, weighs=weight is not None)
    model = _model_of(params, robot, model, frame, weight)
    all_weights = whitening_at(noise, frame.beam_mm(measured))
    nominal_pred, nominal_b = model.predict_with_jacobian(
        np.zeros(len(params)), experiments.q_rad, experiments.wrench, experiments.target)
    check_positions(measured, nominal_pred, source, frame.name)
    model, nominal_b, at_poses = _seen_at_poses(model, nominal_b, all_weights, max_condition,
                                                unseen, (robot, experiments.q_rad, source))
    params, sigma = model.parameters, criterion_sigma_mm(noise)  # the parameters the poses see
    rows, dropped, fit, conditioning, normalised = _fit_dropping(
        model, experiments, measured, all_weights, (nominal_pred, nominal_b), targets,
        (method, xtol, max_iterations, max_condition, sigma, covariance == "scaled"),
        drop_outliers, outlier_threshold)
    weights = None if all_weights is None else all_weights[rows]
    weighted, jac = whiten(fit[2], weights), fit[3]
    check_residuals(weighted, _rows_of(experiments, rows), len(params), sigma, source,
                    accept_residuals, weights is not None)
    information_inverse = inverse_information(whiten(jac, weights))
    scale = _covariance_scale(covariance, weighted, sigma, len(params), source)
    check_compliances(fit[0], information_inverse, sigma * scale, params,
                      robot.compliance_rad_per_Nm if robot.stiffness_stated else None, source,
                      accept_residuals)
    return _result(params, fit, weighted, (sigma * scale) ** 2 * information_inverse, noise,
                   frame, (conditioning, method, time.perf_counter() - start),
                   {"covariance_basis": covariance, "covariance_scale": scale,
                    "rows": rows + 1, "targets": tuple(targets[i] for i in rows),
                    "normalised": normalised, "outlier_threshold": float(outlier_threshold),
                    "dropped": tuple(dropped), **at_poses})


def _checked_options(method: str, covariance: str | None, accept_residuals: bool, unseen: str,
                     outliers: tuple[int, float]) -> str:
    """The covariance (its default with ``accept_residuals``), once the method, the covariance
    and ``unseen`` are each one of theirs and the outlier options (count, threshold) hold."""
    check_outlier_options(*outliers)
    covariance = covariance or ("scaled" if accept_residuals else "stated")
    for what, value, choices in (("identification method", method, _METHODS),
                                 ("covariance", covariance, COVARIANCES),
                                 ("unseen", unseen, UNSEEN)):
        if value not in choices:
            raise InputError(f"unknown {what} {value!r}; choose one of {choices}")
    return covariance


def _seen_at_poses(model, nominal_b, all_weights, max_condition, unseen, where):
    """The model (and nominal B) of the parameters the measured poses see, and the result's
    fields on what merged; raises for the unseen unless they are merged.

    ``where`` = (robot, the measured q (m, n) [rad], the measurements' source, for messages).
    """
    params = model.parameters
    seen = seen_at_poses(whiten(nominal_b, all_weights), params, max_condition)
    if not seen.dropped:
        return model, nominal_b, {}
    robot, q_rad, source = where
    message = f"{source}: {unseen_at_poses_message(seen, robot, q_rad)}"
    if unseen == "refuse" or not seen.clear_gap:
        why = "" if seen.clear_gap else f" ({seen.gap_note}: a merge would bias the rest)"
        error = IdentifiabilityError(message + why)
        error.combinations = seen.dropped_names
        raise error
    kept = [name for name in params.names if name in seen.base_names]
    reduced = dataclasses.replace(model, parameters=kept)
    merged = tuple((seen.names[d], " and ".join(seen.names[seen.base[i]] for i in
                                                 np.flatnonzero(seen.beta[:, column])))
                   for column, d in enumerate(seen.dropped))
    return reduced, nominal_b[..., [params.index(name) for name in kept]], {
        "merged_at_poses": merged,
        "combinations_at_poses": {name: seen.combination(name) for name in seen.merged_into}}


def _fit_dropping(model, experiments, measured, all_weights, nominal, targets, settings,
                  drop_outliers, outlier_threshold):
    """Fit, and while fewer than ``drop_outliers`` rows were dropped and the largest normalised
    residual exceeds the threshold, drop that row and fit again.

    ``settings`` = (method, xtol, max_iterations, max_condition, σ of the criteria, scaled).

    Returns:
        ``(rows, dropped, fit, conditioning, normalised)``: the fitted rows (indices into the
        table), the :class:`Outlier` rows dropped, :func:`_fit`'s result on the rows, their
        conditioning and normalised residuals.
    """
    method, xtol, max_iterations, max_condition, sigma, scaled = settings
    params = model.parameters
    rows, dropped = np.arange(len(measured)), []
    while True:
        weights = None if all_weights is None else all_weights[rows]
        conditioning = check_identifiability(whiten(nominal[1][rows], weights), params,
                                             max_condition)
        fit = _fit(model, _rows_of(experiments, rows), measured[rows],
                   (nominal[0][rows], nominal[1][rows]), method, xtol, max_iterations,
                   conditioning, weights)
        normalised = _normalised(whiten(fit[2], weights), whiten(fit[3], weights), sigma, scaled)
        worst = int(np.nanargmax(normalised)) if np.any(np.isfinite(normalised)) else 0
        if len(dropped) >= drop_outliers or not normalised[worst] > outlier_threshold:
            return rows, dropped, fit, conditioning, normalised
        dropped.append(Outlier(int(rows[worst]) + 1, targets[rows[worst]],
                               float(normalised[worst])))
        rows = np.delete(rows, worst)


def _normalised(weighted: np.ndarray, jacobian: np.ndarray, sigma: float,
                scaled: bool) -> np.ndarray:
    """The rows' normalised residuals (m,); nan against a stated σ of 0, which no residual fits."""
    if sigma > 0:
        return normalised_residuals(weighted / sigma, jacobian, scaled)
    if scaled:  # the residuals' own scale: σ cancels
        return normalised_residuals(weighted, jacobian, scaled)
    return np.full(len(weighted), np.nan)


def _rows_of(experiments: PoseSet, rows: np.ndarray) -> PoseSet:
    """The experiments of the given rows."""
    if len(rows) == len(experiments):
        return experiments
    return experiments.rows(rows)


def _covariance_scale(covariance: str, weighted: np.ndarray, sigma: float, p: int,
                      source: str) -> float:
    """The factor on every standard error: 1 for the stated σ, √(χ²/dof) when scaled."""
    if covariance == "stated":
        return 1.0
    dof = weighted.size - p
    if dof <= 0 or not sigma > 0:
        raise InputError(f"{source}: the covariance cannot be scaled by the residuals: "
                         f"{weighted.size} coordinates leave {dof} degrees of freedom for "
                         f"{p} parameters{'' if sigma > 0 else ' and sigma is 0'}; measure more "
                         f"poses, or use the stated sigma (covariance 'stated')")
    return float(np.sqrt(np.sum(weighted**2) / sigma**2 / dof))


def _result(params, fit, weighted, covariance, noise, frame, run, extra):
    """The result of a fit: ``fit`` = (estimate, convergence, residuals (m, 3) [mm], Jacobian),
    its whitened residuals, the covariance, ``run`` = (conditioning, method, time [s]) and the
    ``extra`` fields (the covariance's basis, rows, outliers)."""
    estimate, convergence, residuals, _ = fit
    conditioning, method, time_s = run
    ssr, dof = float(np.sum(residuals**2)), residuals.size - len(params)
    sigma = criterion_sigma_mm(noise)
    return IdentificationResult(
        parameters=params, estimate=estimate, covariance=covariance,
        sigma_mm=noise.sigma_mm if noise.isotropic else float("nan"),
        sigma_hat_mm=float(np.sqrt(ssr / dof)) if dof > 0 else float("nan"),
        residuals_mm=residuals, rms_mm=float(np.sqrt(ssr / residuals.size)),
        converged=True, time_s=time_s, conditioning=conditioning,
        method=method, noise=describe(noise), frame=frame,
        chi2_per_dof=float(np.sum(weighted**2)) / sigma**2 / dof if dof > 0 and sigma > 0
        else float("nan"), **convergence, **extra,
    )


def _model_of(params: ParameterSet, robot: RobotModel, model: EstimatorModel | None,
              frame: MeasurementFrame, weight: ArmWeight | None = None):
    """The caller's model, checked to identify ``params`` in ``frame``, or the robot file's
    nominal one in ``frame``, carrying ``weight``."""
    if model is None:
        return EstimatorModel.nominal(params, robot, frame=frame, weight=weight)
    if model.parameters != params:
        raise InputError(f"the model identifies {model.parameters.names}, not {params.names}")
    if model.frame.name != frame.name:
        raise InputError(f"the model predicts in the {model.frame.name} frame, but the "
                         f"measurements are in the {frame.name} frame")
    return model


def _fit(model, experiments, measured, nominal, method, xtol, max_iterations, conditioning,
         weights):
    """The estimate, its convergence (the result's fields), residuals (m, 3) [mm] and the
    Jacobian of the covariance.

    ``nominal`` is the model's prediction and Jacobian at X = 0, the linear method's one step;
    ``weights`` the measurements' W (m, 3, 3), or None.
    """
    if method == "linear":
        nominal_pred, nominal_b = nominal
        dx, _, _ = scaled_least_squares_step(whiten(nominal_b, weights)[None],
                                             whiten(measured - nominal_pred, weights)[None])
        residuals = measured - model.predict_mm(dx[0], experiments.q_rad, experiments.wrench,
                                               experiments.target)
        cost = float(np.sum(whiten(residuals, weights) ** 2))
        return dx[0], {"iterations": 1, "damping": float("nan"), "stop_reason": "linear",
                       "cost": cost}, residuals, nominal_b
    core = levenberg_marquardt(model, experiments, measured[None], xtol, max_iterations,
                               None if weights is None else weights[None])
    reason = str(core.stop_reason[0])
    if reason == "statics":
        raise ConvergenceError(_statics_message(model, core))
    if not core.converged[0]:
        why = (f"did not converge in {max_iterations} iterations" if reason == "iterations" else
               f"found no step that lowers the cost (damping {core.damping[0]:.3g}) after "
               f"{core.iterations[0]} iterations")
        raise ConvergenceError(
            f"the damped Gauss–Newton {why}; the plan is probably too poorly conditioned (cond "
            f"{conditioning:.3g}) or the deviations too large for the model: add experiments, "
            f"raise max_iterations, or check that the measurements belong to this robot and tool"
        )
    convergence = {"iterations": int(core.iterations[0]), "damping": float(core.damping[0]),
                   "stop_reason": reason, "cost": float(core.cost[0])}
    return core.estimate[0], convergence, core.residuals_mm[0], core.jacobian[0]


def _statics_message(model, core) -> str:
    """Why a fit stopped at the edge of the region where the model's joint statics converge:
    the compliances it had reached there."""
    params = model.parameters
    shown = [f"{name} = {value:.3g} rad/(N*m)" for name, value, spec in
             zip(params.names, core.estimate[0], params.specs, strict=True)
             if spec.kind == "compliance"]
    return (f"the fit reached compliances where the model's joint statics no longer converge "
            f"(after {core.iterations[0]} iterations): {'; '.join(shown) or 'none identified'}. "
            f"The least-squares estimate lies beyond them: the measurements see some of these "
            f"compliances too weakly to hold them near any joint's value; add loads or poses "
            f"that turn those joints (or identify fewer compliances)")


def _setting(setting, sigma_mm, robot: RobotModel | None):
    """The robot, the parameter set, the tracker's error model, the measurements' frame and the
    model's arm weight, of a resolved scenario or of a bare selection of ``robot`` (isotropic σ,
    the base frame, no weight)."""
    if isinstance(setting, ScenarioOnRobot):
        if robot is not None and robot is not setting.robot:
            raise InputError(f"the scenario is resolved on {setting.robot.mjcf_path.name}, not "
                             f"on {robot.mjcf_path.name}; leave out robot=")
        noise = setting.noise if sigma_mm is None else TrackerNoise(float(sigma_mm))
        return (setting.robot, setting.parameters, noise, MeasurementFrame.of(setting.tracker),
                ArmWeight.of(setting.model, setting.robot))
    if isinstance(setting, str) and setting in SCENARIOS:  # not the robot's set of that name
        raise InputError(f"'{setting}' names a scenario; identify in it on its robot with "
                         f"testbed.resolution.resolve('{setting}', robot)")
    if robot is None:
        raise InputError(f"identifying the parameter set {setting!r} needs its robot: pass "
                         f"robot=, or a scenario resolved on it (testbed.resolution.resolve)")
    sigma = float(DEFAULT_SIGMA_MM if sigma_mm is None else sigma_mm)
    return robot, robot.parameter_set(setting), TrackerNoise(sigma), MeasurementFrame.base(), None
