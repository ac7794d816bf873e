"""The identification Jacobian J(q) = dp/dΠ of a tool point (Wu et al. eq. 2, 5), analytic and batched.

Columns, for a point p and joint frames (origin o_j, axis ω_j) in the base frame:

- a translation of placement i along its axis c moves p along that axis of the frame the
  placement is written in (``ChainPose.shift_direction``), in [mm/mm];
- a rotation of joint j's placement about ρ (``ChainPose.turn_direction``) turns everything after
  it about ρ through o_j: ``ρ × (p - o_j)``, in [mm/rad];
- a zero offset of hinge j turns everything after it about ω_j: ``ω_j × (p - o_j)`` [mm/rad]; of
  slide j, moves it along the slide's axis [mm/mm].

Their derivatives with respect to the joint values (for gradient-based planners) follow from the
motion of each joint k: a free vector x downstream of k turns as ``dx/dq_k = w_k × x`` (w_k = ω_k
for a hinge, 0 for a slide) and the point moves by ``dp/dq_k = v_k``; so dω_j/dq_k = ω_k × ω_j for
k <= j, ``d(p - o_j)/dq_k = w_k × (p - o_j)`` for k < j and v_k for k >= j.
"""

from __future__ import annotations

import numpy as np

from testbed.errors import ParameterError
from testbed.estimator.serial_chain import MM_PER_M, ChainPose
from testbed.estimator.vectors import cross, cross_components_first
from testbed.robot.parameters import ParameterSet


def point_jacobian(pose: ChainPose, point: str = "smr") -> tuple[np.ndarray, np.ndarray]:
    """The joint Jacobian of a tool point, split into its linear and angular parts.

    Returns:
        ``(v, w)``, each of shape (..., n, 3): ``v[..., j, :] = dp/dq_j``, ``ω_j × (p - o_j)`` in
        [mm/rad] for a hinge and ``1000 a_j`` in [mm/m] for a slide along a_j; ``w[..., j, :]``
        the angular part, ω_j for a hinge and 0 for a slide.
    """
    return pose.derived(("point_jacobian", point), lambda: _point_jacobian(pose, point))


def _point_jacobian(pose: ChainPose, point: str) -> tuple[np.ndarray, np.ndarray]:
    p = pose.point(point)
    origins, axes = pose.frames_components_first or (_components_first(pose.origins),
                                                     _components_first(pose.axes))
    arms = p.reshape(-1, 3).T[:, None, :] - origins  # p - o_j, (3, n, N)
    v = _batch_first(cross_components_first(axes, arms), pose.axes.shape[:-2])
    slides = pose.chain.prismatic
    if not slides.any():
        return v, pose.axes
    v[..., slides, :] = MM_PER_M * pose.axes[..., slides, :]
    return v, np.where(slides[:, None], 0.0, pose.axes)


def point_jacobian_derivative(pose: ChainPose, point: str = "smr") -> tuple[np.ndarray, np.ndarray]:
    """Derivatives of :func:`point_jacobian` with respect to the joint values.

    Returns:
        ``(dv, dw)``, each of shape (..., n, n, 3): entry ``[..., k, j, :]`` is the derivative of
        column j with respect to q_k, in [mm/rad^2] and [1/rad] (per [m] for a slide k).
    """
    return pose.derived(("point_jacobian_derivative", point),
                        lambda: _point_jacobian_derivative(pose, point))


def _point_jacobian_derivative(pose: ChainPose, point: str) -> tuple[np.ndarray, np.ndarray]:
    n = pose.chain.n_joints
    v, w = point_jacobian(pose, point)
    before = (np.arange(n)[:, None] <= np.arange(n)[None, :])[..., None]  # k <= j
    # column j is v_j = ω_j × (p - o_j) (1000 a_j for a slide): for k <= j, ω_j and p - o_j turn
    # with joint k and, by the Jacobi identity, dv_j/dq_k = ω_k × v_j; for k > j, ω_j stays and
    # p moves by v_k, so dv_j/dq_k = ω_j × v_k. A slide's ω is 0, so one product covers both.
    batch = v.shape[:-2]
    w_last, v_last = _components_first(w), _components_first(v)
    turned = cross_components_first(w_last[:, :, None], v_last[:, None, :])  # [:, k, j]: ω_k × v_j
    before = before[None]  # (1, n, n, 1) in the components-first layout
    dv = np.where(before, turned, np.swapaxes(turned, 1, 2))
    dw = cross_components_first(w_last[:, :, None], w_last[:, None, :]) * before
    return _batch_first(dv, batch), _batch_first(dw, batch)


def geometric_jacobian(pose: ChainPose, parameters, point: str = "smr") -> np.ndarray:
    """J of a tool point for geometric parameters, shape (..., 3, p), in [mm/mm] and [mm/rad]."""
    params = _geometric(pose, parameters)
    v, _ = point_jacobian(pose, point)
    p = pose.point(point)
    columns = []
    for spec in params.specs:
        if spec.kind == "length":
            columns.append(_shift_column(pose, spec, point))
        elif spec.kind == "rotation":
            columns.append(cross(pose.turn_direction(spec.index, spec.axis),
                                    p - pose.origins[..., spec.index, :]))
        elif spec.kind == "frame":
            columns.append(_frame_column(spec.axis, p))
        elif pose.chain.prismatic[spec.index]:
            columns.append(pose.axes[..., spec.index, :])
        else:
            columns.append(v[..., spec.index, :])
    return np.stack(columns, axis=-1)


def geometric_jacobian_derivative(pose: ChainPose, parameters, point: str = "smr") -> np.ndarray:
    """dJ/dq of a tool point, shape (..., n, 3, p): entry [..., k, :, c] = d(column c)/d(q_k)."""
    params = _geometric(pose, parameters)
    n = pose.chain.n_joints
    v, w = point_jacobian(pose, point)
    dv, _ = point_jacobian_derivative(pose, point)
    out = [None] * len(params.specs)
    lengths = [c for c, spec in enumerate(params.specs) if spec.kind == "length"]
    if lengths:  # all translation columns turned at once: one product, not one per parameter
        columns = np.stack([_shift_column(pose, params.specs[c], point) for c in lengths], -2)
        # the joints before the placement turn its direction (all of them for tool and SMR)
        upstream = np.arange(n)[:, None] < np.array([params.specs[c].index for c in lengths])
        turned = cross_components_first(_components_first(w)[:, :, None], _components_first(columns)[:, None])
        turned = _batch_first(turned * upstream[None, ..., None], v.shape[:-2])
        for i, c in enumerate(lengths):
            out[c] = turned[..., :, i, :]
    for c, spec in enumerate(params.specs):
        if spec.kind == "length":
            continue
        if spec.kind == "rotation":
            out[c] = _turn_column_derivative(pose, spec.index, spec.axis, v, w, point)
        elif spec.kind == "frame":
            out[c] = _frame_column(spec.axis, v) if spec.axis >= 3 else np.zeros_like(v)
        elif pose.chain.prismatic[spec.index]:
            out[c] = dv[..., :, spec.index, :] / MM_PER_M
        else:
            out[c] = dv[..., :, spec.index, :]
    return np.stack(out, axis=-1)


def identification_jacobian(chain, q_rad, parameters, point="smr", deviation=None, chunk=4096):
    """J for many configurations at once, evaluated in cache-sized chunks.

    Args:
        chain: The estimator's :class:`~testbed.estimator.serial_chain.SerialChain`.
        q_rad: Configurations, shape (N, n), in [rad] ([m] for slides).
        parameters: A parameter set (name, union or list) of geometric parameters.
        point: The tool point (``"smr"`` or ``"flange"``).
        deviation: Optional deviation of the model the Jacobian is taken at.
        chunk: Configurations per numpy pass; a few thousand keep the temporaries in cache.

    Returns:
        Shape (N, 3, p), in [mm/mm] and [mm/rad].
    """
    q = np.asarray(q_rad, dtype=float).reshape(-1, chain.n_joints)
    params = chain.parameters.parameter_set(parameters)
    out = np.empty((q.shape[0], 3, len(params)))
    for start in range(0, q.shape[0], chunk):
        pose = chain.forward(q[start : start + chunk], deviation)
        out[start : start + chunk] = geometric_jacobian(pose, params, point)
    return out


def _shift_column(pose: ChainPose, spec, point: str) -> np.ndarray:
    column = pose.shift_direction(spec.index, spec.axis)
    n = pose.chain.n_joints
    if spec.index > n and point != pose.chain.targets[spec.index - n - 1]:
        # a target site's shift moves that target alone
        return np.zeros(np.broadcast_shapes(column.shape, pose.tool_origin.shape))
    return column


def _frame_column(axis: int, p: np.ndarray) -> np.ndarray:
    """A base-frame parameter's column at the nominal registration, in base-frame coordinates:
    a translation moves every point by e_axis, a turn about e moves p by e × p (docs/cell.md).
    Applied to joint columns v (..., n, 3) it gives the derivative of the turn's column."""
    if axis < 3:
        return np.broadcast_to(np.eye(3)[axis], p.shape).copy()
    return cross(np.eye(3)[axis - 3], p)


def _turn_column_derivative(pose: ChainPose, joint: int, which: int, v, w, point: str):
    """d(ρ × (p - o_j))/dq_k, shape (..., n, 3): ρ and o_j move with the joints before j."""
    n = pose.chain.n_joints
    rho = pose.turn_direction(joint, which)[..., None, :]
    r = (pose.point(point) - pose.origins[..., joint, :])[..., None, :]
    upstream = (np.arange(n) < joint)[:, None]
    d_rho = cross(w, rho) * upstream
    d_r = np.where(upstream, cross(w, r), v)
    return cross(d_rho, r) + cross(rho, d_r)


def _geometric(pose: ChainPose, parameters) -> ParameterSet:
    params = pose.chain.parameters.parameter_set(parameters)
    if params.mask("compliance").any():
        raise ParameterError(
            f"compliances {params.compliances.names} have no geometric Jacobian; use the "
            f"elastostatic matrix A(q, w) (testbed.estimator.elastostatic) or the observation matrix B"
        )
    return params


def _components_first(vectors: np.ndarray) -> np.ndarray:
    """Vectors (..., n, 3) as a contiguous (3, n, N) array, N the flattened batch.

    The pairwise products of the Jacobian's derivative then run along the batch: numpy loops over
    the inner axis, and an inner axis of 3 or n costs several times the arithmetic.
    """
    n = vectors.shape[-2]
    return np.ascontiguousarray(vectors.reshape(-1, n, 3).transpose(2, 1, 0))


def _batch_first(values: np.ndarray, batch: tuple) -> np.ndarray:
    """A (3, ..., N) array from the components-first layout back as (*batch, ..., 3)."""
    moved = np.ascontiguousarray(np.moveaxis(values, (0, -1), (-1, 0)))
    return moved.reshape(batch + values.shape[1:-1] + (3,))
