"""Compensation: the joint angles that put the identified robot's target site on a given position.

A robot program is written for the nominal model; the identified model says where the robot really
puts its site, sagging under its weight and the load (:class:`IdentifiedModel`). For a target
position t (of a target site, under a load, in the base or the tracker frame) the compensated
command is a configuration q with p(X̂; q, w) = t near a seed q_s, p the identified model's
prediction (deflection and weight included), X̂ the identified estimate. A position fixes 3 of a
6-axis arm's 6 freedoms; the other 3 (the orientation) are left free, and the smallest joint change
takes them. The seed is the nominal joint target where the user gives one (a taught pose), else
the nominal model's own solution from the robot's ``home`` keyframe (:func:`nominal_from_home`):
the nominal program's configuration, which the compensation changes by a degree or so (more near
a singularity, where a millimetre takes a large turn).

Solved by damped Gauss–Newton steps from the seed on the model's joint Jacobian J = dp/dq (exact:
the offsets' columns of :meth:`EstimatorModel.predict_with_jacobian` are the joints' own, springs
and weight in them), each the least-norm joint change that the linearised model says reaches t,

    Δq = Jᵀ (J Jᵀ + λ² I)⁻¹ r,   r = t − p(X̂; q, w),

then moved along the solution set towards the seed (the part of q_s − q in the null space of J,
then Gauss–Newton back onto t) until that part is below a millionth of the change: the first-order
condition of the nearest configuration, min ‖q − q_s‖ subject to p(X̂; q, w) = t (a joint held at
its limit excepted). λ, shrinking with |r|, bounds the steps near a singularity and vanishes at
the solution; a step that does not reduce |r| is retried shorter. All targets are solved together,
one batched model evaluation per iteration. The joint limits are kept as the model file states
them, the model's box and the controller's range (linear in the model's angles,
:class:`~testbed.robot.controller_angles.ControllerAngles`): a limit a step would push beyond from
its bound is held (the step projected on its null space) while the other joints move, and a step
is cut where it meets another limit (an active set). A target is reached when |r| <
:data:`TOLERANCE_MM`; every other is reported with why. Units: [mm], [rad] ([m] for a slide).
"""

from __future__ import annotations

import functools
from dataclasses import dataclass

import numpy as np

from testbed.errors import InputError
from testbed.estimator.estimator_model import EstimatorModel
from testbed.estimator.identified_model import IdentifiedModel
from testbed.pose_set import PoseSet

TOLERANCE_MM = 1e-6  # |achieved − target| of a reached target
_AIM = 1e-3  # of the tolerance: where the iteration stops (rounding of positions is ~1e-12 mm)
_MAX_STEP_RAD = 0.25  # a longer step is shortened: far seeds move in several linearised steps
_ITERATIONS = 200
_STALL_ITERATIONS, _STALL = 25, 0.99
# λ in [mm/rad], against singular values of J of ~1e3 mm/rad, times |r| [mm] up to 1: it bounds
# the steps near a singularity and vanishes at the solution, where a fixed λ would slow the steps
_DAMPING = 1.0
_ON_BOUND_RAD = 1e-9  # a joint this near its limit is on it ([m] for a slide)
# of the reach (an upper bound of the nominal site's distance from the first joint): a target
# farther is not tried; the margin covers the identified deviations and the frame's misplacement
_REACH_MARGIN = 0.05
_EDGE_MM_PER_RAD = 50.0  # dp/dq's smallest singular value of a singular arm (~1e3 elsewhere)
_SMALLEST_SCALE = 1e-9  # of a step retried shorter and shorter: no step reduces |r| there
_NEAREST = 1e-6  # the part of q_s − q along the solution set at the nearest configuration, of q_s − q
_MOVES = 30  # towards the seed, at most; most solutions need one or two
_SHORTEST_MOVE = 1e-3  # of the first: a move retried shorter than this stops (a limit in the way)
_MM_PER_M = 1000.0


@dataclass(frozen=True, eq=False)
class JointSolution:
    """Configurations solved for target positions, one per target.

    Attributes:
        q_rad: Shape (m, n), the model's joint values, [rad] ([m] for slides); the last iterate
            where the target was not reached.
        residual_mm: Shape (m, 3), achieved − target at ``q_rad``, [mm].
        reached: Shape (m,), |residual| < :data:`TOLERANCE_MM` inside the joint limits.
        reasons: Why each target not reached was not ("" for a reached one).
        iterations: The Gauss–Newton iterations the slowest target took.
    """

    q_rad: np.ndarray
    residual_mm: np.ndarray
    reached: np.ndarray
    reasons: tuple[str, ...]
    iterations: int


class JointModel:
    """The identified model's target positions and their exact joint Jacobian dp/dq.

    The model's parameters with every joint's zero offset added (those not identified held at 0):
    an offset moves its joint as the command does, so its column of dp/dX is dp/dq_j. At the
    estimate it is the identified robot (:meth:`positions`); at zero, the nominal, rigid robot
    the program was written for (:meth:`nominal`).

    Args:
        identified: The identified model.
        frame: ``"base"`` (the robot's parameters alone) or ``"tracker"`` (the identified
            placement applied); as :meth:`IdentifiedModel.predict_mm`.
    """

    def __init__(self, identified: IdentifiedModel, frame: str):
        model, keep = identified.model_in(frame)  # the same refusals as predict's
        robot = identified.robot
        used = list(model.parameters.names)
        offsets = list(robot.parameters.named_sets["offsets"])
        names = used + [name for name in offsets if name not in used]
        self.model = EstimatorModel.nominal(names, robot, frame=model.frame, weight=model.weight)
        order = {name: i for i, name in enumerate(self.model.parameters.names)}
        self.estimate = np.zeros(len(order))
        self.estimate[[order[name] for name in used]] = identified.estimate[keep]
        by_joint = {spec.index: order[spec.name] for spec in self.model.parameters.specs
                    if spec.kind == "offset"}
        self._joint_columns = np.array([by_joint[j] for j in range(robot.n_joints)])
        # an offset of a slide is in [mm], its command in [m]
        self._per_command = np.where(robot.prismatic, _MM_PER_M, 1.0)
        self.robot = robot

    def positions(self, experiments: PoseSet, values: np.ndarray | None = None) -> np.ndarray:
        """Target positions at the experiments, shape (m, 3), [mm] (the estimate by default)."""
        values = self.estimate if values is None else values
        return self.model.predict_mm(values, experiments.q_rad, experiments.wrench,
                                     experiments.target)

    def with_jacobian(self, q_rad: np.ndarray, like: PoseSet, values: np.ndarray | None = None):
        """Positions (m, 3) [mm] and dp/dq (m, 3, n) [mm/rad] ([mm/m]) at ``q_rad`` under the
        loads and targets of ``like``."""
        values = self.estimate if values is None else values
        positions, jacobian = self.model.predict_with_jacobian(values, q_rad, like.wrench,
                                                               like.target)
        return positions, jacobian[..., self._joint_columns] * self._per_command

    @functools.cached_property
    def nominal_values(self) -> np.ndarray:
        """X = 0: the nominal geometry, rigid joints, the frame at its nominal placement."""
        return np.zeros_like(self.estimate)

    def nominal(self, experiments: PoseSet) -> np.ndarray:
        """Where the nominal model puts the target site at the experiments, (m, 3), [mm]."""
        return self.positions(experiments, self.nominal_values)


def compensate(joints: JointModel, targets_mm: np.ndarray, seeds: PoseSet) -> JointSolution:
    """The configurations nearest to the seeds that put the identified robot on the targets.

    Args:
        joints: The identified model in the targets' frame.
        targets_mm: Shape (m, 3), the target positions, [mm].
        seeds: Shape (m,) experiments: the seed configurations, with each target's load and site.
    """
    return _solve(joints, joints.estimate, targets_mm, seeds, "the identified model")


def nominal_ik(joints: JointModel, targets_mm: np.ndarray, seeds: PoseSet) -> JointSolution:
    """The nominal model's configurations nearest to the seeds that reach the targets."""
    return _solve(joints, joints.nominal_values, targets_mm, seeds, "the nominal model")


def nominal_from_home(joints: JointModel, targets_mm: np.ndarray, like: PoseSet) -> JointSolution:
    """The nominal model's solutions from the robot's ``home`` keyframe, under the loads and at
    the sites of ``like``; a target not reached from there is tried again from ``home`` turned
    about the first joint towards it (the targets behind the robot, which a path from ``home``
    would have to swing past a singularity or a limit to reach).

    Raises:
        InputError: the robot file has no ``home`` keyframe.
    """
    robot = joints.robot
    if "home" not in robot.keyframes:
        raise InputError(f"{robot.mjcf_path.name} has no home keyframe to start the targets' "
                         f"joint solutions from; give seed joint columns with the targets")
    home = np.broadcast_to(robot.keyframes["home"], like.q_rad.shape)
    first = nominal_ik(joints, targets_mm, PoseSet(home, like.wrench, like.target))
    again = np.flatnonzero(~first.reached)
    if robot.prismatic[0] or not again.size:
        return first
    turned = home[again].copy()
    turned[:, 0] += _turn_towards(joints, robot.keyframes["home"], targets_mm[again])
    turned[:, 0] = np.clip(turned[:, 0], robot.lower_rad[0], robot.upper_rad[0])
    subset = like.rows(again)
    second = nominal_ik(joints, targets_mm[again], PoseSet(turned, subset.wrench, subset.target))
    better = second.reached
    q, residual = first.q_rad.copy(), first.residual_mm.copy()
    reached, reasons = first.reached.copy(), list(first.reasons)
    rows = again[better]
    q[rows], residual[rows], reached[rows] = (second.q_rad[better], second.residual_mm[better],
                                              True)
    for row in rows:
        reasons[row] = ""
    return JointSolution(q, residual, reached, tuple(reasons),
                         max(first.iterations, second.iterations))


def _turn_towards(joints: JointModel, home: np.ndarray, targets_mm: np.ndarray) -> np.ndarray:
    """The turn of the first joint [rad], shape (m,), in (-π, π], that brings the nominal site at
    ``home`` round to each target's side (its azimuth about the first joint's axis)."""
    pose = joints.model.chain.forward(home[None, :])
    axis, origin = pose.axes[0, 0], pose.origins[0, 0]
    site = joints.model.chain.position(home[None, :], joints.model.point)[0]
    towards = joints.model.frame.to_base(targets_mm) - origin  # nominal frame: a seed's accuracy
    start = site - origin
    u = start - axis * (start @ axis)
    v = towards - np.outer(towards @ axis, axis)
    return np.arctan2(np.cross(u, v) @ axis, v @ u)


def _distance_from_first_joint_mm(joints: JointModel, targets_mm: np.ndarray) -> np.ndarray:
    """Each target's distance from the first joint's anchor, shape (m,), [mm] (the frame at its
    nominal placement: a bound's accuracy)."""
    anchor = joints.model.chain.forward(np.zeros((1, joints.robot.n_joints))).origins[0, 0]
    return np.linalg.norm(joints.model.frame.to_base(targets_mm) - anchor, axis=1)


def _solve(joints: JointModel, values: np.ndarray, targets_mm: np.ndarray, seeds: PoseSet,
           what: str) -> JointSolution:
    """Damped least-norm Gauss–Newton from the seeds, every target at once (the module's steps),
    then each solution moved along the solution set towards its seed (:func:`_towards_seeds`)."""
    robot = joints.robot
    targets_mm = np.asarray(targets_mm, dtype=float)
    if targets_mm.shape != (len(seeds), 3):
        raise InputError(f"{len(seeds)} seeds need {len(seeds)} targets of 3 coordinates, got "
                         f"shape {targets_mm.shape}")
    limits = _Limits(robot)
    seed = np.clip(seeds.q_rad, robot.lower_rad, robot.upper_rad)
    distance = _distance_from_first_joint_mm(joints, targets_mm)
    within = distance <= robot.reach_mm * (1 + _REACH_MARGIN)
    q, error, iterations = _gauss_newton(joints, values, targets_mm, seeds, seed, limits, within)
    reached = error < TOLERANCE_MM
    q, error = _towards_seeds(joints, values, targets_mm, seeds, seed, q, error, limits, reached)
    reasons = [""] * len(q)
    missed = np.flatnonzero(~reached)
    if missed.size:
        jacobian = joints.with_jacobian(q[missed], seeds.rows(missed), values)[1]
        smallest = np.linalg.svd(jacobian, compute_uv=False)[:, -1]
    for row, singular in zip(missed, smallest if missed.size else (), strict=True):
        why = (f"the closest configuration is singular (dp/dq's smallest singular value "
               f"{singular:.3g} mm/rad): the target lies beyond the workspace's edge there, the "
               f"arm stretched or folded" if singular < _EDGE_MM_PER_RAD else
               "outside the workspace, beyond a joint limit on the way, or past a singularity")
        reasons[row] = (f"{what} does not reach the target to {TOLERANCE_MM:g} mm from its seed "
                        f"(closest {error[row]:.3g} mm after {iterations} iterations): {why}; "
                        f"give seed joint columns near the pose meant")
    for row in np.flatnonzero(~within):
        reasons[row] = (f"the target is {distance[row]:.1f} mm from the first joint, beyond the "
                        f"robot's reach of {robot.reach_mm:.1f} mm")
    outside = ~robot.within_controller_range(q)
    for row in np.flatnonzero(outside & reached):
        reasons[row] = robot.controller_range_violation(q[row:row + 1])[1]
    residual = joints.with_jacobian(q, seeds, values)[0] - targets_mm
    return JointSolution(q, residual, reached & ~outside, tuple(reasons), iterations)


def _gauss_newton(joints, values, targets_mm, experiments, start, limits, active):
    """The damped least-norm Gauss–Newton iteration of the ``active`` rows from ``start``, (m, n):
    the configurations (m, n), |r| (m,) [mm] and the iterations taken.

    A step that does not reduce |r| is retried a quarter as long; a target stops when |r| is a
    thousandth of the tolerance, when no step, however short, reduces it, or when |r| fell by
    less than a hundredth over the last :data:`_STALL_ITERATIONS` iterations (the iteration
    creeping along a limit or a singularity towards a target it cannot reach).
    """
    lower, upper = joints.robot.lower_rad, joints.robot.upper_rad
    q, active = start.copy(), active.copy()
    positions, jacobian = joints.with_jacobian(q, experiments, values)
    error = np.linalg.norm(targets_mm - positions, axis=1)
    active &= error >= _AIM * TOLERANCE_MM
    scale, checkpoint = np.ones(len(q)), error.copy()
    iterations = 0
    for iterations in range(1, _ITERATIONS + 1):  # noqa: B007 - the count is reported
        rows = np.flatnonzero(active)
        if not rows.size:
            break
        step = limits.feasible_step(q[rows], jacobian[rows], targets_mm[rows] - positions[rows],
                                    _DAMPING * np.minimum(1.0, error[rows]), scale[rows])
        trial = np.clip(q[rows] + step, lower, upper)  # the box to the last bit
        new_positions, new_jacobian = joints.with_jacobian(trial, experiments.rows(rows), values)
        new_error = np.linalg.norm(targets_mm[rows] - new_positions, axis=1)
        better = new_error < error[rows]
        taken = rows[better]
        q[taken], positions[taken], jacobian[taken] = (trial[better], new_positions[better],
                                                       new_jacobian[better])
        error[taken] = new_error[better]
        scale[rows] = np.where(better, np.minimum(1.0, 4 * scale[rows]), scale[rows] / 4)
        finished = (better & (new_error < _AIM * TOLERANCE_MM)) | (scale[rows] < _SMALLEST_SCALE)
        active[rows[finished]] = False
        if iterations % _STALL_ITERATIONS == 0:  # a target |r| no longer approaches is given up
            active &= error < _STALL * checkpoint
            checkpoint = error.copy()
    return q, error, iterations


def _towards_seeds(joints, values, targets_mm, experiments, seed, q, error, limits, reached):
    """The reached solutions moved along the solution set towards their seeds: the part of
    q_s − q in the null space of J (the step the linearised problem min ‖q − q_s‖, p = t takes),
    then Gauss–Newton back onto the target; kept where it lands nearer the seed, within the
    limits, retried a quarter as long where not. Stops when that part is below :data:`_NEAREST`
    of q_s − q: the first-order condition of the nearest configuration."""
    q, error, scale = q.copy(), error.copy(), np.ones(len(q))
    active = reached.copy()
    for _ in range(_MOVES):
        rows = np.flatnonzero(active)
        if not rows.size:
            break
        jacobian = joints.with_jacobian(q[rows], experiments.rows(rows), values)[1]
        away = seed[rows] - q[rows]
        along = away - _step(jacobian, np.einsum("mij,mj->mi", jacobian, away),
                             np.zeros(len(rows)), shorten=False)
        size = np.linalg.norm(along, axis=1)
        trial = q[rows] + scale[rows, None] * along
        inside = np.all(trial @ limits.matrix.T <= limits.bounds, axis=1)
        moved, moved_error, _ = _gauss_newton(joints, values, targets_mm[rows],
                                              experiments.rows(rows), trial, limits, inside)
        nearer = (inside & (moved_error < TOLERANCE_MM)
                  & (np.linalg.norm(seed[rows] - moved, axis=1) < np.linalg.norm(away, axis=1)))
        q[rows[nearer]], error[rows[nearer]] = moved[nearer], moved_error[nearer]
        scale[rows] = np.where(nearer, np.minimum(1.0, 4 * scale[rows]), scale[rows] / 4)
        nearest = size < _NEAREST * np.linalg.norm(away, axis=1) + 1e-15
        active[rows[nearest | (scale[rows] < _SHORTEST_MOVE)]] = False
    return q, error


class _Limits:
    """The joint limits as linear constraints A q ≤ b on the model's values: the model's box and,
    where the file states one, the controller's range (:class:`ControllerAngles`), shape (k, n)."""

    def __init__(self, robot):
        n = robot.n_joints
        rows, bounds = [np.eye(n), -np.eye(n)], [robot.upper_rad, -robot.lower_rad]
        controller = robot.controller
        if controller is not None and controller.has_range:
            rows.append(controller.limit_gradient())
            # limit_values(q) = A_c q - b_c: its value at q = 0 is -b_c
            bounds.append(-controller.limit_values(np.zeros(n)))
        self.matrix, self.bounds = np.concatenate(rows), np.concatenate(bounds)

    def feasible_step(self, q, jacobian, residual, damping, scale) -> np.ndarray:
        """The least-norm step of :func:`_step` (times ``scale``, (m,)) that keeps A q ≤ b, shape
        (m, n): the limits a step would push beyond from their bound are held (the step
        projected on their null space, a few rounds until none is pushed), and the step is cut
        where it meets another."""
        slack = self.bounds - q @ self.matrix.T  # (m, k), ≥ 0 inside
        on_bound = slack < _ON_BOUND_RAD
        held = np.zeros_like(on_bound)
        step = _step(jacobian, residual, damping)
        for _ in range(q.shape[1]):
            pushed = on_bound & ~held & (step @ self.matrix.T > 0)
            if not pushed.any():
                break
            held |= pushed
            normals = self.matrix[None] * held[..., None]  # (m, k, n), the held rows
            inverse = np.linalg.pinv(normals @ np.swapaxes(normals, 1, 2))
            projector = np.eye(q.shape[1]) - np.swapaxes(normals, 1, 2) @ inverse @ normals
            step = _step(jacobian @ projector, residual, damping)
        step = step * scale[:, None]
        rate = step @ self.matrix.T
        meets = ~held & (rate > 0)
        fraction = np.where(meets, np.clip(slack, 0, None) / np.where(meets, rate, 1.0), np.inf)
        return step * np.minimum(1.0, fraction.min(axis=1))[:, None]


def _step(jacobian: np.ndarray, residual: np.ndarray, damping: np.ndarray,
          shorten: bool = True) -> np.ndarray:
    """Δq = Jᵀ (J Jᵀ + λ² I)⁻¹ r of each row, shortened to :data:`_MAX_STEP_RAD` unless not
    ``shorten``.

    Args:
        jacobian: J, shape (m, 3, n), the held joints' columns zero.
        residual: r = target − position, shape (m, 3), [mm].
        damping: λ, shape (m,), [mm/rad].
    """
    gram = jacobian @ np.swapaxes(jacobian, 1, 2) + damping[:, None, None] ** 2 * np.eye(3)
    step = np.einsum("mji,mj->mi", jacobian, np.linalg.solve(gram, residual[..., None])[..., 0])
    if not shorten:
        return step
    norm = np.linalg.norm(step, axis=1, keepdims=True)
    return step * np.minimum(1.0, _MAX_STEP_RAD / np.maximum(norm, 1e-300))


@dataclass(frozen=True, eq=False)  # holds arrays
class LandingPrediction:
    """What the identified covariance predicts for the RMS distance at which the robot driven by
    compensated commands lands from its targets.

    The estimate's error z ~ N(0, Σ) is one for all targets, so RMS² = zᵀ Σ^½ M Σ^½ z / N with
    M = Σᵢ JᵢᵀJᵢ (Jᵢ = dpᵢ/dX at the driven poses): a weighted sum of χ²₁ of the eigenvalues of
    Σ^½ M Σ^½ / N, not a χ² of 3N degrees of freedom. Its quantiles are drawn.

    Attributes:
        rms_mm: sqrt(E[RMS²]), [mm].
        low_mm: The interval's lower end, [mm].
        high_mm: Its upper end, [mm].
        probability: The interval's probability.
        weights: The χ²₁ weights, the eigenvalues of Σ^½ M Σ^½ / N, [mm²].
        samples: Draws of the RMS, [mm].
    """

    rms_mm: float
    low_mm: float
    high_mm: float
    probability: float
    weights: np.ndarray
    samples: np.ndarray

    @property
    def relative_variance(self) -> float:
        """Var(RMS²) / E[RMS²]²: how much one set of targets' RMS² may stray from its mean."""
        return float(2 * np.sum(self.weights**2) / self.weights.sum() ** 2)

    def quantile_of(self, rms_mm: float) -> float:
        """The share of the predicted distribution below ``rms_mm``."""
        return float(np.mean(self.samples < rms_mm))


def landing_prediction(identified: IdentifiedModel, driven: PoseSet, probability: float = 0.99,
                       draws: int = 200_000, seed: int = 1) -> LandingPrediction:
    """The predicted RMS landing distance of ``driven`` (compensated commands, their loads and
    sites) and its central interval of ``probability`` (:class:`LandingPrediction`)."""
    _, jacobian = identified.model.predict_with_jacobian(identified.estimate, driven.q_rad,
                                                         driven.wrench, driven.target)
    lam, vectors = np.linalg.eigh(identified.covariance_matrix)
    root = vectors * np.sqrt(np.clip(lam, 0.0, None)) @ vectors.T
    information = np.einsum("nip,niq->pq", jacobian, jacobian) / len(driven)
    weights = np.clip(np.linalg.eigvalsh(root @ information @ root), 0.0, None)
    samples = np.sqrt(np.random.default_rng(seed).standard_normal((draws, weights.size)) ** 2
                      @ weights)
    tail = (1.0 - probability) / 2
    low, high = np.quantile(samples, [tail, 1.0 - tail])
    return LandingPrediction(float(np.sqrt(weights.sum())), float(low), float(high), probability,
                             weights, samples)

