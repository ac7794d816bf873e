"""Damped Gauss–Newton (Levenberg–Marquardt) on the estimator's nonlinear model, T sets at once.

The core of :func:`testbed.estimator.identification.identify` and of the Monte-Carlo validation:
from nominal, with the model's exact Jacobian, columns scaled to unit RMS (so mm, rad and
rad/(N*m) solve alike, :func:`~testbed.estimator.information.scaled_least_squares_step`), each
measurement weighted by W = Σ^(-1/2) when the tracker's error model is not isotropic
(:mod:`~testbed.estimator.weighting`).

Each step solves (J̃ᵀJ̃ + λ·3m·I) dz = J̃ᵀr̃ in the scaled parameters z, where J̃ᵀJ̃ has the
diagonal 3m: λ is Marquardt's damping relative to the normal matrix's diagonal. It starts at
``_MIN_DAMPING``, where the step is the Gauss–Newton step to ~1e-12, and stays there while the
steps lower the cost Σ‖Wᵢrᵢ‖²: a fit Gauss–Newton converges on takes its steps, no more. A step
that does not lower the cost, or that the model cannot evaluate (joint statics that no longer
converge), is refused: the set stays where it was, λ goes to ``_INITIAL_DAMPING`` (from the floor)
or *= ν, ν doubling with each refusal in a row; after a kept step λ follows Nielsen's rule on the
gain ratio ρ (the cost's fall over the fall the linear model predicts): λ *= max(1/3,
1 − (2ρ − 1)³), down to the floor (Nielsen 1999; Madsen, Nielsen & Tingleff 2004, *Methods for
non-linear least squares problems*, §3.2). Near the minimum the cost cannot judge a step: its
rounding (residuals of ~1e-13 mm on coordinates of metres) is ~1e-10 of it, so a step predicted to
lower it by less than ``_COST_ROUNDOFF`` of it is kept as it is, the Gauss–Newton step of a
converging fit; judged by the cost, it would be refused and the fit would stall ~1e-7 (relative)
short of the minimum. Gauss–Newton alone takes every step: an SMR a few mm off the last joint's
axis, measured on axis sweeps, gives a near-null direction along which its first step flies to a
singular normal matrix; the damped step stays where the model is good. Where both converge, they
stop at the same stationary point.

Each set has its own damping and stops on its own (stopped sets are frozen, so a set's estimate
does not depend on which other sets share the batch; a batch the model cannot evaluate is halved
until the failing sets stand alone), for the first of these reasons:

- ``"step"``: a kept (or round-off-small) step below ``xtol (xtol + ‖z‖)`` in scaled parameters,
  with λ at most ``_STEP_DAMPING`` (a step the damping made small is no sign of a minimum);
- ``"gradient"``: every column of J̃ at most ``gtol`` from orthogonal to the residual r̃
  (cos of the angle), the first-order optimality of a least-squares fit, or r̃ = 0;
- ``"cost"``: ``_STALLED_STEPS`` undamped steps in a row each lowering the cost by less than
  ``_STALL`` of it: the fit sits at its round-off floor, where the step tolerance may never be met;
- ``"iterations"``: the iteration limit (not converged);
- ``"damping"``: λ above ``_MAX_DAMPING`` without a step that lowers the cost (not converged);
- ``"statics"``: the same, the last refused step one the model could not evaluate, or
  ``_EDGE_FAILURES`` such steps: the minimum lies beyond the parameters where the model's joint
  statics converge, and the damped steps would only creep along that edge (not converged).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from testbed.errors import ConvergenceError
from testbed.estimator.estimator_model import EstimatorModel
from testbed.estimator.weighting import whiten
from testbed.pose_set import PoseSet

XTOL = 1e-10  # relative step tolerance, in scaled parameters
_GTOL = 1e-12  # largest cos(column, residual) of a stationary point
MAX_ITERATIONS = 200  # steps tried, kept or refused
_INITIAL_DAMPING = 1e-4  # λ after a refused undamped step, relative to the normal matrix's diagonal
_MIN_DAMPING = 1e-12
_MAX_DAMPING = 1e10
_COST_ROUNDOFF = 1e-9  # a step predicted to lower the cost by less is kept unjudged
_FASTEST_DECREASE = 1.0 / 3.0  # the smallest factor on λ after a kept step (Nielsen's)
_STALL = 1e-12  # a kept step lowering the cost by less, relative, is stalled
_STALLED_STEPS = 3  # stalled undamped steps in a row that end a fit (its round-off floor)
_STEP_DAMPING = 1.0  # largest λ of a small step that ends a fit
_EDGE_FAILURES = 5  # steps the model cannot evaluate that end a fit at the edge of its region
_STOP_REASONS = ("step", "gradient", "cost", "iterations", "damping", "statics")
_CONVERGED_REASONS = ("step", "gradient", "cost")


@dataclass(frozen=True)
class LevenbergMarquardtResult:
    """The batched core's output for T measurement sets of one plan.

    Attributes:
        estimate: Shape (T, p).
        residuals_mm: Shape (T, m, 3), measured minus predicted at the estimate.
        jacobian: dp/dX at the estimate, shape (T, m, 3, p).
        iterations: Steps tried (kept or refused), shape (T,).
        converged: Shape (T,): stopped for ``"step"``, ``"gradient"`` or ``"cost"``.
        damping: λ at the stop, relative to the normal matrix's diagonal, shape (T,).
        stop_reason: Why each set stopped, one of :data:`_STOP_REASONS`, shape (T,).
        cost: Σ‖Wᵢrᵢ‖² at the estimate, shape (T,), in [mm²] without weights (W in [1/mm]:
            dimensionless with them).
    """

    estimate: np.ndarray
    residuals_mm: np.ndarray
    jacobian: np.ndarray
    iterations: np.ndarray
    converged: np.ndarray
    damping: np.ndarray
    stop_reason: np.ndarray
    cost: np.ndarray


def levenberg_marquardt(model: EstimatorModel, experiments: PoseSet,
                        measured_mm: np.ndarray, xtol: float = XTOL,
                        max_iterations: int = MAX_ITERATIONS, weights: np.ndarray | None = None,
                        gtol: float = _GTOL) -> LevenbergMarquardtResult:
    """Nonlinear least squares for T measurement sets of the same plan at once, from nominal.

    Args:
        model: The estimator's model (nominal chain and identified parameters).
        experiments: The plan, m experiments.
        measured_mm: SMR measurements, shape (T, m, 3), in [mm].
        xtol: Relative tolerance on the column-scaled step.
        max_iterations: Iteration limit (steps tried, kept or refused).
        weights: W = Σ^(-1/2) of each measurement, shape (T, m, 3, 3) [1/mm]
            (:mod:`~testbed.estimator.weighting`); None weighs every coordinate alike.
        gtol: Largest cos(column, residual) of a stationary point.

    Raises:
        ConvergenceError: the model cannot be evaluated at nominal.
    """
    measured = np.asarray(measured_mm, dtype=float)
    trials, p = measured.shape[0], len(model.parameters)
    x = np.zeros((trials, p))
    pred, jac, ok = _evaluate(model, experiments, x)
    if not ok.all():
        raise ConvergenceError(
            "the model's joint statics do not converge at the nominal parameters: check the "
            "compliances (µrad/(N*m) are 1e-6) and the loads (N, N*m) of the plan")
    cost = _cost(measured - pred, weights)
    damping = np.full(trials, _MIN_DAMPING)  # the Gauss–Newton step first
    growth = np.full(trials, 2.0)  # Nielsen's ν: the factor on λ after a refused step
    iterations = np.zeros(trials, dtype=int)
    stalls = np.zeros(trials, dtype=int)  # stalled steps in a row
    failures = np.zeros(trials, dtype=int)  # steps the model could not evaluate
    reason = np.full(trials, "", dtype=object)
    for it in range(1, max_iterations + 1):
        active = np.flatnonzero(reason == "")
        if active.size == 0:
            break
        w = None if weights is None else weights[active]
        jac_w = whiten(jac[active], w).reshape(active.size, -1, p)
        res_w = whiten(measured[active] - pred[active], w).reshape(active.size, -1)
        stationary = _stationary(jac_w, res_w, gtol)
        reason[active[stationary]] = "gradient"
        moving = ~stationary
        active, jac_w, res_w = active[moving], jac_w[moving], res_w[moving]
        if active.size == 0:
            break
        dx, dz_norm, scale, predicted = _damped_step(jac_w, res_w, damping[active])
        trial_x = x[active] + dx
        trial_pred, trial_jac, evaluated = _evaluate(model, experiments, trial_x)
        trial_cost = _cost(measured[active] - trial_pred,
                           None if weights is None else weights[active])
        small = dz_norm <= xtol * (xtol + np.linalg.norm(scale * trial_x, axis=-1))
        unjudged = predicted <= _COST_ROUNDOFF * cost[active]  # below what the cost resolves
        keep = evaluated & ((trial_cost < cost[active]) | small | unjudged)
        # undamped steps the cost cannot tell from none, several in a row: the fit is at its
        # round-off floor (one alone may be a converging step the step tolerance takes next)
        stalled = keep & (damping[active] <= _MIN_DAMPING) & (
            cost[active] - trial_cost <= _STALL * cost[active])
        stalls[active] = np.where(stalled, stalls[active] + 1, np.where(keep, 0, stalls[active]))
        gain = (cost[active] - trial_cost) / np.where(predicted > 0, predicted, np.inf)
        kept = active[keep]
        x[kept], pred[kept], jac[kept] = trial_x[keep], trial_pred[keep], trial_jac[keep]
        cost[kept] = trial_cost[keep]
        damping_used = damping[active]
        failures[active] += ~evaluated
        damping[active], growth[active] = _next_damping(damping[active], growth[active], keep,
                                                        gain)
        iterations[active] = it
        # a small step counts only when the damping did not make it small (a fit held at the edge
        # of the statics' region takes ever smaller damped steps without being at a minimum)
        reason[active[keep & small & (damping_used <= _STEP_DAMPING)]] = "step"
        reason[active[(stalls[active] >= _STALLED_STEPS) & ~small]] = "cost"
        limit = ~keep & (damping[active] > _MAX_DAMPING)
        reason[active[limit]] = np.where(evaluated[limit], "damping", "statics")
        reason[active[~evaluated & (failures[active] >= _EDGE_FAILURES)]] = "statics"
    reason[reason == ""] = "iterations"
    return LevenbergMarquardtResult(x, measured - pred, jac, iterations,
                                    np.isin(reason, _CONVERGED_REASONS), damping,
                                    reason.astype(str), cost)


def _next_damping(damping: np.ndarray, growth: np.ndarray, keep: np.ndarray, gain: np.ndarray):
    """λ and ν after a step of each set: a kept step lowers λ by Nielsen's factor on its gain
    ratio (down to the undamped floor), a refused one raises it by ν (from the floor straight to
    ``_INITIAL_DAMPING``: doubling from 1e-12 would take some eight more refusals) and doubles ν."""
    decrease = np.maximum(_FASTEST_DECREASE, 1.0 - (2.0 * np.clip(gain, 0.0, 1.0) - 1.0) ** 3)
    kept = np.maximum(damping * decrease, _MIN_DAMPING)
    refused = np.where(damping <= _MIN_DAMPING, _INITIAL_DAMPING, damping * growth)
    return np.where(keep, kept, refused), np.where(keep, 2.0, 2.0 * growth)


def _evaluate(model: EstimatorModel, experiments: PoseSet, x: np.ndarray):
    """Predictions (T, m, 3) and Jacobians (T, m, 3, p) at x (T, p), and which sets the model
    could evaluate (T,): a set whose joint statics fail gets nan and ``False``.

    The model fails a whole batch for one set's statics: the batch is halved until the failing
    sets stand alone, about 2 log2(T) evaluations per failing set instead of one per set.
    """
    q, wrench = experiments.q_rad, experiments.wrench
    try:
        pred, jac = model.predict_with_jacobian(x[:, None, :], q, wrench, experiments.target)
        return pred, jac, np.ones(len(x), dtype=bool)
    except ConvergenceError:
        pass
    m, p = len(experiments), x.shape[-1]
    pred, jac = np.full((len(x), m, 3), np.nan), np.full((len(x), m, 3, p), np.nan)
    ok = np.zeros(len(x), dtype=bool)
    if len(x) > 1:  # only when some set's step left the statics' region
        half = len(x) // 2
        for part in (slice(0, half), slice(half, None)):
            pred[part], jac[part], ok[part] = _evaluate(model, experiments, x[part])
    return pred, jac, ok


def _cost(residuals_mm: np.ndarray, weights: np.ndarray | None) -> np.ndarray:
    """Σ‖Wᵢrᵢ‖² of residuals (T, m, 3), shape (T,); inf where a residual is nan."""
    cost = np.sum(whiten(residuals_mm, weights) ** 2, axis=(-1, -2))
    return np.where(np.isfinite(cost), cost, np.inf)


def _stationary(jac_w: np.ndarray, res_w: np.ndarray, gtol: float) -> np.ndarray:
    """Whether each set's residual (T, 3m) is orthogonal to its Jacobian's columns (T, 3m, p)
    within ``gtol`` (cos of the angle), or zero."""
    res_norm = np.linalg.norm(res_w, axis=-1)
    col_norm = np.linalg.norm(jac_w, axis=-2)
    gradient = np.abs(np.einsum("trp,tr->tp", jac_w, res_w))
    cosine = gradient / np.where(col_norm > 0, col_norm, 1.0)
    return np.max(cosine, axis=-1) <= gtol * res_norm


def _damped_step(jac_w: np.ndarray, res_w: np.ndarray, damping: np.ndarray):
    """Marquardt steps dx of T sets: (J̃ᵀJ̃ + λ·3m·I) dz = J̃ᵀr̃ with J̃ = J / c, columns of unit
    RMS, x = z / c.

    Returns:
        ``(dx, ‖dz‖, c, fall)`` of shapes (T, p), (T,), (T, p), (T,); c in [mm per parameter
        unit], ``fall`` the cost's fall the linear model predicts, dzᵀ(J̃ᵀr̃ + λ·3m·dz).
    """
    rows = jac_w.shape[1]
    scale = np.sqrt(np.mean(jac_w * jac_w, axis=1))
    scale = np.where(scale > 0, scale, 1.0)
    scaled = jac_w / scale[:, None, :]
    normal = np.swapaxes(scaled, -1, -2) @ scaled
    normal = normal + (damping * rows)[:, None, None] * np.eye(jac_w.shape[-1])
    rhs = np.einsum("trp,tr->tp", scaled, res_w)
    dz = np.linalg.solve(normal, rhs[..., None])[..., 0]
    fall = np.einsum("tp,tp->t", dz, rhs + (damping * rows)[:, None] * dz)
    return dz / scale, np.linalg.norm(dz, axis=-1), scale, fall
