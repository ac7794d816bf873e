"""The planners' objective: batched criterion values of many candidate plans, and the analytic
gradient of ρ0² with respect to the joint angles and load magnitudes of every experiment.

A plan is ``q`` (..., m, n) [rad] (n joints; [m] for a slide) and load magnitudes ``force``
(..., m) [N] (a vertical force pulling down, fz = -F; zeros in unloaded scenarios). Its observation
matrices are B(q, F) = [J(q), F A(q, u)] with u the unit downward force: A is linear in the wrench,
so dB/dF = [0, A(q, u)], and dB/dq = [dJ/dq, F dA(q, u)/dq]. With the arm's weight in the model
(``[model] gravity``) the springs hold its torques too, and B(q, F) = [J, F A(q, u) + A_w(q)]
(:mod:`testbed.estimator.arm_weight`): dB/dF is unchanged, dB/dq gains dA_w/dq. The gradient
is the chain rule of ``criteria.rho0.rho0_squared_gradient`` (dρ0²/dB) with
``observation.observation_matrix_derivative``.
With a range-dependent tracker model the matrices are whitened, W B with W = Σ^(-1/2) at the beam
from the tracker head's nominal place to the nominal SMR (:mod:`testbed.estimator.weighting`), and
the gradient carries W's own change with the pose: d(WB)/dq = W dB/dq + (dW/dp v) B.

For the search, the nonlinear work-cell constraints (C3 tool tilt, C4 SMR height, radius and box)
enter as a smooth quadratic penalty on their normalised violation, with its own analytic gradient;
the joint limits (C1) and the load range (C2) are boxes the planners clip to.

A tool with several targets (the problem's ``targets``) stacks each pose's rows per target: B of
an experiment is (3T, p), every target's three coordinates, so the information matrix sums over
poses and targets; the test pose is read at its ``test_target``. The work-cell constraints bind on
the first target's point, ``smr`` (the one the constraints name).

Everything is evaluated in chunks of about ``_CHUNK_POSES`` poses to keep the temporaries in cache.
"""

from __future__ import annotations

import numpy as np

from testbed.criteria.registry import RHO0, criterion_values
from testbed.criteria.rho0 import rho0_squared_gradient
from testbed.estimator.arm_weight import ArmWeight
from testbed.estimator.geometric_jacobian import point_jacobian
from testbed.estimator.information import blind_plans, information_condition_number
from testbed.estimator.observation import observation_matrix, observation_matrix_derivative
from testbed.estimator.vectors import cross
from testbed.estimator.weighting import criterion_sigma_mm, whiten, whitening_at
from testbed.planning.acceptance_margin import AcceptanceMargin
from testbed.planning.problem import LOAD_DIRECTION, PlanningProblem
from testbed.robot.wrench import Wrench

_CHUNK_POSES = 2048
_LENGTH_SCALE_MM = 100.0  # C4 violations are normalised by this length in the penalty
_TILT_SCALE = 0.1  # C3 violations (a cosine difference) are normalised by this
CONTROLLER_LIMIT_SCALE_RAD = 0.1  # C1's controller range (a linear constraint) in the penalty
_PENALTY_MARGIN = 0.01  # normalised: the penalty starts slightly inside the feasible set


class Objective:
    """Criterion, gradient and constraint penalty of plans of one planning problem."""

    def __init__(self, problem: PlanningProblem):
        self.problem = problem
        self.chain = problem.chain
        self.parameters = problem.parameters
        self.noise = problem.scenario.noise
        self.sigma_mm = criterion_sigma_mm(self.noise)  # σ, or 1 for whitened matrices
        self.head_mm = problem.scenario.tracker.head_mm
        self.compliance_columns = self.parameters.mask("compliance")
        self.loaded = problem.loaded
        self._unit = Wrench(LOAD_DIRECTION, np.zeros(3)) if self.loaded else None
        self.weight = ArmWeight.of(problem.scenario.model, problem.robot)
        self.points = problem.targets  # every experiment measures each
        test_pose = self.chain.forward(problem.test_q_rad)
        test_point = problem.test_target
        self.test_b = self._with_weight(
            observation_matrix(test_pose, problem.test_wrench, self.parameters, test_point),
            test_pose, point=test_point)
        c = problem.constraints
        self._cos_tilt = float(np.cos(np.deg2rad(c.max_tool_tilt_deg)))
        self._acceptance = None  # C7 in a cell: smooth and analytic, so the descent sees it
        if problem.feasibility.has_cell:
            tracker = problem.scenario.tracker
            self._acceptance = (AcceptanceMargin.of(
                problem.robot, problem.feasibility.spreads, tracker.acceptance_half_angle_deg,
                problem.feasibility.cell.keep_probability), np.asarray(tracker.smr_axis),
                tracker.head_mm)
        self._box = None
        if c.workspace_box_mm is not None:
            self._box = tuple(np.asarray(b, dtype=float) for b in c.workspace_box_mm)

    # -- plan values ---------------------------------------------------------------------------

    def observation(self, q_rad: np.ndarray, force_N: np.ndarray | None = None) -> np.ndarray:
        """B of every experiment, shape (..., 3T, p): each target's rows in turn."""
        q = np.asarray(q_rad, dtype=float)
        pose = self.chain.forward(q)
        wrench = self._wrench(q.shape[:-1])
        return np.concatenate([whiten(self._with_weight(self._scale_loads(
            observation_matrix(pose, wrench, self.parameters, point), force_N), pose,
            point=point), self._weights(pose, point)) for point in self.points], axis=-2)

    def values(self, q_rad: np.ndarray, force_N: np.ndarray | None = None) -> np.ndarray:
        """Criterion values (to minimise) of plans (..., m, n), shape (...); ρ0 in [mm]."""
        return self._per_plan(q_rad, force_N, self._chunk_values)

    def rho0_mm(self, q_rad: np.ndarray, force_N: np.ndarray | None = None) -> np.ndarray:
        """ρ0 of plans (..., m, n), shape (...), in [mm], whatever the problem's criterion."""
        return self._per_plan(q_rad, force_N, self._chunk_rho0)

    def conditioning(self, q_rad: np.ndarray, force_N: np.ndarray | None = None) -> np.ndarray:
        """cond(D M D), the Jacobi-scaled information matrix's condition number, shape (...)."""
        return information_condition_number(self.observation(q_rad, force_N))

    def rho0_squared_gradient(self, q_rad: np.ndarray, force_N: np.ndarray | None = None):
        """ρ0² [mm²] of plans (..., m, n) and its gradients.

        Returns:
            ``(rho0², d/dq, d/dF)`` of shapes (...), (..., m, n) in [mm²/rad] and (..., m) in
            [mm²/N] (zeros in unloaded scenarios). Singular plans: ``inf`` and zero gradients.
        """
        q, force, lead = self._flat(q_rad, force_N)
        value = np.empty(q.shape[0])
        dq = np.empty(q.shape)
        df = np.empty(force.shape)
        for s in self._chunks(q):
            value[s], dq[s], df[s], _ = self._chunk_gradient(q[s], force[s], penalty=False)
        return value.reshape(lead), dq.reshape(lead + q.shape[1:]), df.reshape(lead + force.shape[1:])

    def search_terms(self, q_rad: np.ndarray, force_N: np.ndarray, weight: float):
        """What a gradient planner needs per plan, at once: the search function
        f = log ρ0² + weight * penalty, its gradients, ρ0² and whether the plan is feasible.

        Returns:
            ``(f (N,), df/dq (N, m, n), df/dF (N, m), rho0² (N,), feasible (N,))`` for N plans of
            shape (N, m, n); joint limits and load bounds are assumed clipped by the caller.
        """
        q, force, _ = self._flat(q_rad, force_N)
        n = q.shape[0]
        out = (np.empty(n), np.empty(q.shape), np.empty(force.shape), np.empty(n),
               np.empty(n, dtype=bool))
        for s in self._chunks(q):
            value, dq, df, (pen, dpen_q, dpen_f, feasible) = self._chunk_gradient(
                q[s], force[s], penalty=True
            )
            finite = np.isfinite(value) & (value > 0)
            safe = np.where(finite, value, 1.0)
            out[0][s] = np.where(finite, np.log(safe), np.inf) + weight * pen
            out[1][s] = dq / safe[:, None, None] + weight * dpen_q
            out[2][s] = df / safe[:, None] + weight * dpen_f
            out[3][s] = value
            out[4][s] = feasible & finite
        return out

    # -- internals -----------------------------------------------------------------------------

    def _weights(self, pose, point: str = "smr") -> np.ndarray | None:
        """W = Σ^(-1/2) at the nominal target of each pose (None for the isotropic model)."""
        return whitening_at(self.noise, pose.point(point) - self.head_mm)

    def _whitened_derivative(self, pose, b, db, weights, v, point: str = "smr"):
        """d(W B)/dq = W dB/dq + (dW/dp · v) B, shape (N, n, 3, p), with W (N, 3, 3) at the
        target and v (N, n, 3) its joint Jacobian."""
        beam = pose.point(point) - self.head_mm
        dw_dq = np.einsum("nabk,njk->njab", self.noise.whitening_derivative(beam), v)
        return weights[:, None] @ db + dw_dq @ b[:, None]

    def _with_weight(self, b, pose, derivative: bool = False, point: str = "smr"):
        """B (or dB/dq) of a target with the arm's weight's compliance columns added, if the
        model has it."""
        if self.weight is None:
            return b
        if derivative:
            return b + self.weight.observation_columns_derivative(pose, self.parameters, point)
        return b + self.weight.observation_columns(pose, self.parameters, point)

    def _wrench(self, batch):
        if not self.loaded:
            return None
        return Wrench(np.broadcast_to(LOAD_DIRECTION, batch + (3,)), np.zeros(batch + (3,)))

    def _scale_loads(self, b, force_N):
        if not self.loaded:
            return b
        force = np.zeros(b.shape[:-2]) if force_N is None else np.asarray(force_N, dtype=float)
        scale = np.where(self.compliance_columns, force[..., None], 1.0)
        return b * scale[..., None, :]

    def _flat(self, q_rad, force_N):
        q = np.asarray(q_rad, dtype=float)
        lead = q.shape[:-2]
        m = q.shape[-2]
        force = np.zeros(lead + (m,)) if force_N is None else np.asarray(force_N, dtype=float)
        force = np.broadcast_to(force, lead + (m,))
        return q.reshape(-1, m, q.shape[-1]), force.reshape(-1, m), lead

    def _chunks(self, q):
        step = max(1, _CHUNK_POSES // q.shape[1])
        return [slice(i, i + step) for i in range(0, q.shape[0], step)]

    def _per_plan(self, q_rad, force_N, function):
        q, force, lead = self._flat(q_rad, force_N)
        out = np.empty(q.shape[0])
        for s in self._chunks(q):
            out[s] = function(self.observation(q[s], force[s]))
        return out.reshape(lead)

    def _chunk_values(self, plan_b):
        values = criterion_values(self.problem.criterion, plan_b, self.test_b, self.sigma_mm)
        return np.where(blind_plans(plan_b, self.parameters), np.inf, values)

    def _chunk_rho0(self, plan_b):
        values = criterion_values(RHO0, plan_b, self.test_b, self.sigma_mm)
        return np.where(blind_plans(plan_b, self.parameters), np.inf, values)

    def _chunk_gradient(self, q, force, penalty):
        n, m, joints = q.shape
        flat_q = q.reshape(-1, joints)
        pose = self.chain.forward(flat_q)
        flat_f = force.reshape(-1)
        parts = [self._target_terms(pose, flat_f, point) for point in self.points]
        b, db, b_unit = (np.concatenate(terms, axis=-2) for terms in zip(*parts, strict=True))
        jacobian = point_jacobian(pose, "smr")  # (v, w) of the first target, for the penalty
        p, rows = b.shape[-1], b.shape[-2]
        value, d_plan, _ = rho0_squared_gradient(
            b.reshape(n, m, rows, p), self.test_b, self.sigma_mm
        )
        value = np.where(blind_plans(b.reshape(n, m, rows, p), self.parameters), np.inf, value)
        d_flat = d_plan.reshape(n * m, rows, p)
        dq = np.einsum("nrc,nkrc->nk", d_flat, db).reshape(n, m, joints)
        df = np.zeros((n, m))
        if self.loaded:
            cols = self.compliance_columns
            df = np.einsum("nrc,nrc->n", d_flat[..., cols], b_unit[..., cols]).reshape(n, m)
        terms = self._penalty(pose, jacobian, flat_f, n, m, flat_q) if penalty else None
        return value, dq, df, terms

    def _target_terms(self, pose, flat_f, point: str):
        """One target's rows of every experiment: B (N, 3, p), dB/dq (N, n, 3, p) and B at unit
        load (N, 3, p), with the weight's columns, whitened at the target."""
        wrench = self._wrench(flat_f.shape)
        b_unit = observation_matrix(pose, wrench, self.parameters, point)
        db = observation_matrix_derivative(pose, wrench, self.parameters, point)
        b = self._with_weight(self._scale_loads(b_unit, flat_f), pose, point=point)
        if self.loaded:
            db = self._scale_loads(db, flat_f[:, None])
        db = self._with_weight(db, pose, derivative=True, point=point)
        weights = self._weights(pose, point)
        if weights is not None:
            v, _ = point_jacobian(pose, point)
            db = self._whitened_derivative(pose, b, db, weights, v, point)
            b, b_unit = whiten(b, weights), whiten(b_unit, weights)
        return b, db, b_unit

    def _penalty(self, pose, jacobian, force, n, m, q):
        """Quadratic penalty on normalised C3/C4 (a cell's C7, a controller range of C1)
        violations, its gradients and exact feasibility; ``jacobian`` is the SMR's (v, w), ``q``
        the configurations (N, n)."""
        smr = pose.point("smr")  # (N, 3)
        v, w = jacobian  # dp/dq_k = v[:, k, :]
        c = self.problem.constraints
        radius = np.hypot(smr[:, 0], smr[:, 1])
        safe_r = np.maximum(radius, 1e-9)
        g = [c.min_smr_height_mm - smr[:, 2], c.min_smr_radius_mm - radius]
        dg = [-v[:, :, 2], -(smr[:, 0, None] * v[:, :, 0] + smr[:, 1, None] * v[:, :, 1]) / safe_r[:, None]]
        scales = [_LENGTH_SCALE_MM, _LENGTH_SCALE_MM]
        if self._box is not None:
            lo, hi = self._box
            for axis in range(3):
                g += [smr[:, axis] - hi[axis], lo[axis] - smr[:, axis]]
                dg += [v[:, :, axis], -v[:, :, axis]]
                scales += [_LENGTH_SCALE_MM, _LENGTH_SCALE_MM]
        if self._acceptance is not None:
            margin, axis, head = self._acceptance  # the half-angle narrowed by z(p) σ̂
            cosine = _incidence_cosine(pose, axis, head, v, w, dg)
            beam_mm = np.linalg.norm(head - smr, axis=-1)
            g.append(margin.cosine_limit(cosine, -dg[-1], beam_mm) - cosine)
            scales.append(_TILT_SCALE)
        controller = self.problem.robot.controller
        if controller is not None and controller.has_range:  # linear: dg/dq is a constant
            values, gradient = controller.limit_values(q), controller.limit_gradient()
            g += list(values.T)
            dg += [np.broadcast_to(row, v.shape[:2]) for row in gradient]
            scales += [CONTROLLER_LIMIT_SCALE_RAD] * len(gradient)
        g = np.stack(g, -1)
        dg = np.stack(dg, -2)  # (N, n_g, n)
        scales = np.asarray(scales)
        h = g / scales + _PENALTY_MARGIN
        active = np.maximum(h, 0.0)
        pen = np.sum(active**2, axis=-1)
        dpen_q = np.einsum("ng,ngk->nk", 2.0 * active / scales, dg)
        dpen_f = np.zeros_like(force)
        feasible = np.all(g <= 0.0, axis=-1)
        if self.loaded:
            z_tool = pose.tool_rotation[:, :, 2]
            tilt = self._cos_tilt + z_tool[:, 2]  # g3 = cos(tilt_max) - (-z_tool · e_z)
            dtilt = cross(w, z_tool[:, None, :])[:, :, 2]
            ht = tilt / _TILT_SCALE + _PENALTY_MARGIN
            at = np.maximum(ht, 0.0)
            if self.problem.loads_required:
                weight, dweight = np.ones_like(force), np.zeros_like(force)
                binds = np.ones_like(force, dtype=bool)
            else:
                # C3 binds only where a load is applied: weighting by F/F_max keeps it smooth
                weight = force / self.problem.max_force_N
                dweight = np.full_like(force, 1.0 / self.problem.max_force_N)
                binds = force > 0.0
            pen = pen + weight * at**2
            dpen_q = dpen_q + (weight * 2.0 * at / _TILT_SCALE)[:, None] * dtilt
            dpen_f = dweight * at**2
            feasible &= ~binds | (tilt <= 0.0)
            low = self.problem.min_force_N
            feasible &= (force >= low) | ((not self.problem.loads_required) & (force == 0.0))
        return (pen.reshape(n, m).sum(-1), dpen_q.reshape(n, m, -1), dpen_f.reshape(n, m),
                feasible.reshape(n, m).all(-1))


def _incidence_cosine(pose, axis, head_mm, v, w, dg):
    """cos of the angle between the SMR's opening axis and the beam to the tracker head, shape (N,);
    appends its negated derivative d(-cos)/dq (N, n) to ``dg``.

    With a = R_tool axis and u = (h − p)/|h − p|: da/dq_k = w_k × a, du/dq_k = −(I − u uᵀ) v_k / r.
    """
    a = pose.tool_rotation @ axis
    beam = head_mm - pose.point("smr")
    r = np.linalg.norm(beam, axis=-1)
    u = beam / r[:, None]
    along = np.einsum("nkc,nc->nk", v, u)
    dcos = (np.einsum("nkc,nc->nk", cross(w, a[:, None, :]), u)
            - (np.einsum("nkc,nc->nk", v, a) - along * np.sum(a * u, -1)[:, None]) / r[:, None])
    dg.append(-dcos)
    return np.sum(a * u, axis=-1)
