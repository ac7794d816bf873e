"""The information matrix of a plan: its scaling, factorisation, conditioning and identifiability.

The information matrix M = Σ BᵢᵀBᵢ (Wu et al. eq. 10-11) mixes columns in [mm/mm], [mm/rad] and
[mm per rad/(N*m)], ten orders of magnitude apart, so it is always *Jacobi-scaled* before it is
factorised or inverted: D M D with D = diag(M)^-1/2 has a unit diagonal, and D M D equals
B̃ᵀB̃ for B̃ the stacked B with its columns normalised to unit length. Two condition numbers follow,
one the square of the other, and their names say which is which:

- :func:`information_condition_number`: cond(D M D), the testbed's scale-free conditioning, reported
  with every plan (``plan.json``, ``summary.json`` and the identification's ``conditioning``);
- ``testbed.criteria.classical.observation_condition_number``: σ1/σp of B̃, the classical criterion
  of Zhuang, Wang & Roth (1994), whose square is the first.

Neither changes when a parameter is rescaled (mm vs m, rad vs mrad).

A plan that cannot see a parameter combination has a (near) null vector u of D M D; in physical
parameters the combination is D u. :func:`check_identifiability` names it in the scaled
coefficients, which compare like with like: "k1" for a dead column, "0.71·theta6 − 0.71·d6" for two
parameters that move the SMR alike.
"""

from __future__ import annotations

import numpy as np

from testbed.errors import IdentifiabilityError
from testbed.robot.parameters import KINDS, ParameterSet, parameter_set

SINGULAR_EIGENVALUE = 1e-12  # smallest eigenvalue of D M D still treated as invertible
MAX_CONDITION = 1e12  # largest cond(D M D) accepted (1e6 for the column-normalised B)
DEAD_COLUMN = 1e-9  # a column this small relative to its kind's largest is rounding noise
_SHOWN_COEFFICIENT = 0.05  # smaller coefficients of a null combination are left out of its name


def information_matrix(plan_b: np.ndarray) -> np.ndarray:
    """M = Σ BᵢᵀBᵢ (Wu et al. eq. 10-11) of plans ``plan_b`` (..., m, 3, p), shape (..., p, p)."""
    plan_b = np.asarray(plan_b, dtype=float)
    rows = plan_b.reshape(plan_b.shape[:-3] + (-1, plan_b.shape[-1]))
    return np.swapaxes(rows, -1, -2) @ rows


def jacobi_scaled(info: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """D M D and D = diag(M)^-1/2 of information matrices (..., p, p).

    A zero column keeps D = 1, so it stays a zero row and column of D M D (singular, not nan).

    Returns:
        ``(D M D, D)`` of shapes (..., p, p) and (..., p); D in [parameter unit per mm].
    """
    diag = np.diagonal(info, axis1=-2, axis2=-1)
    scale = 1.0 / np.sqrt(np.where(diag > 0, diag, 1.0))
    return info * scale[..., :, None] * scale[..., None, :], scale


def scaled_cholesky(info: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Cholesky factor L of D M D (so M = D⁻¹ L Lᵀ D⁻¹), and which plans are invertible.

    A plan is invertible when no column is zero and the smallest eigenvalue of D M D exceeds
    ``SINGULAR_EIGENVALUE``. The pivots are a cheap screen (λ_min ≤ min pivot²): the eigenvalues
    are computed only when some pivot is small, so a rare matrix with a tiny eigenvalue but no small
    pivot passes as invertible (and scores a large ρ0 rather than ``inf``). Singular plans get
    L = I, so that the batch solves on; their results must be masked with ``ok``.

    Args:
        info: Information matrices M, shape (..., p, p).

    Returns:
        ``(D, L, ok)`` of shapes (..., p), (..., p, p) and (...).
    """
    diag = np.diagonal(info, axis1=-2, axis2=-1)
    ok = np.all(diag > 0, axis=-1)
    scaled, scale = jacobi_scaled(info)
    p = info.shape[-1]
    scaled = np.where(ok[..., None, None], scaled, np.eye(p))
    try:
        chol = np.linalg.cholesky(scaled)
        pivots = np.diagonal(chol, axis1=-2, axis2=-1)
        weak = np.min(pivots, axis=-1) ** 2 < SINGULAR_EIGENVALUE
        if not np.any(weak & ok):
            return scale, chol, ok
    except np.linalg.LinAlgError:
        pass
    smallest = np.linalg.eigvalsh(scaled)[..., 0]
    ok = ok & (smallest > SINGULAR_EIGENVALUE)
    scaled = np.where(ok[..., None, None], scaled, np.eye(p))
    return scale, np.linalg.cholesky(scaled), ok


def inverse_information(plan_b: np.ndarray) -> np.ndarray:
    """M⁻¹ = D (D M D)⁻¹ D of plans (..., m, 3, p), shape (..., p, p), in the parameters' units².

    The plans must be identifiable (see :func:`check_identifiability`); a singular one raises
    ``numpy.linalg.LinAlgError``.
    """
    scaled, scale = jacobi_scaled(information_matrix(plan_b))
    return np.linalg.inv(scaled) * scale[..., :, None] * scale[..., None, :]


def information_condition_number(plan_b: np.ndarray) -> np.ndarray:
    """cond(D M D), the scale-free conditioning of plans (..., m, 3, p), shape (...).

    The 2-norm condition number of the Jacobi-scaled information matrix; the square of
    ``observation_condition_number``. ``inf`` when singular to working precision (cond ≥ 1/ε), as
    in :func:`check_identifiability`.
    """
    scaled, _ = jacobi_scaled(information_matrix(plan_b))
    cond = np.linalg.cond(scaled)
    return np.where(cond < 1.0 / np.finfo(float).eps, cond, np.inf)


def unit_columns(plan_b: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The stacked B̃ of plans (..., m, 3, p) with unit-length columns, and the columns' lengths.

    Returns:
        ``(B̃, norms)`` of shapes (..., 3m, p) and (..., 1, p); a zero column stays zero.
    """
    plan_b = np.asarray(plan_b, dtype=float)
    rows = plan_b.reshape(plan_b.shape[:-3] + (-1, plan_b.shape[-1]))
    norms = np.linalg.norm(rows, axis=-2, keepdims=True)
    return rows / np.where(norms > 0, norms, 1.0), norms


def scaled_least_squares_step(jac: np.ndarray, residual: np.ndarray):
    """Least-squares steps dx minimising ‖J dx − r‖ for T Jacobians at once (Gauss–Newton).

    The columns are scaled to unit RMS, z = c ⊙ x with c in [mm per parameter unit] (√(3m) / D),
    so that the step is solved, and measured, in the displacement it causes: the normal matrix is
    3m · D M D.

    Args:
        jac: Jacobians dp/dX, shape (T, m, 3, p).
        residual: Residuals r, shape (T, m, 3), in [mm].

    Returns:
        ``(dx, ‖dz‖, c)`` of shapes (T, p), (T,), (T, p).

    Raises:
        IdentifiabilityError: a normal matrix is singular.
    """
    t, p = jac.shape[0], jac.shape[-1]
    rows = jac.reshape(t, -1, p)
    scale = np.sqrt(np.mean(rows * rows, axis=1))
    scale = np.where(scale > 0, scale, 1.0)
    scaled = rows / scale[:, None, :]
    normal = np.swapaxes(scaled, -1, -2) @ scaled
    rhs = np.einsum("trp,tr->tp", scaled, residual.reshape(t, -1))
    try:
        dz = np.linalg.solve(normal, rhs[..., None])[..., 0]
    except np.linalg.LinAlgError:
        raise IdentifiabilityError(
            "the information matrix became singular during the iteration; check the plan with "
            "testbed.estimator.information.check_identifiability or use fewer parameters"
        ) from None
    return dz / scale, np.linalg.norm(dz, axis=-1), scale


def dead_columns(plan_b: np.ndarray, parameters) -> np.ndarray:
    """Which parameters one plan's B cannot see at all, shape (p,) of bool.

    A column is *dead* when it is zero or negligible: at most ``DEAD_COLUMN`` times the largest
    column of the same kind (so in the same unit). An SMR on the A6 axis gives the θ6 column
    rounding noise of 1e-13 mm/rad, which Jacobi scaling alone would blow up to a unit column.

    Args:
        plan_b: The plan's observation matrices, shape (m, 3, p).
        parameters: The parameter set of the columns.
    """
    params = parameter_set(parameters)
    _, norms = unit_columns(plan_b)
    norms = norms.reshape(-1)
    dead = np.zeros(len(params), dtype=bool)
    for kind in KINDS:
        mask = params.mask(kind)
        if mask.any():
            dead |= mask & (norms <= DEAD_COLUMN * norms[mask].max())
    return dead


def blind_plans(plan_b: np.ndarray, parameters) -> np.ndarray:
    """Which of many plans (..., m, 3, p) have a dead column (:func:`dead_columns`), shape (...).

    Jacobi scaling makes a criterion blind to a column's size, so a plan that measures a
    parameter 1e-13 as strongly as its kin scores like any other, and identification then refuses
    it; criteria call such plans singular.
    """
    plan_b = np.asarray(plan_b, dtype=float)
    rows = plan_b.reshape(plan_b.shape[:-3] + (-1, plan_b.shape[-1]))
    # the columns' lengths (..., p); einsum sums the stacked rows in one pass, a third of the time
    # of a norm over two axes
    return blind_columns(np.sqrt(np.einsum("...rp,...rp->...p", rows, rows)), parameters)


def blind_columns(norms: np.ndarray, parameters) -> np.ndarray:
    """Which plans have a dead column (:func:`blind_plans`), given the lengths of their stacked
    B's columns ``norms`` (..., p); shape (...)."""
    params = parameter_set(parameters)
    blind = np.zeros(norms.shape[:-1], dtype=bool)
    for kind in KINDS:
        mask = params.mask(kind)
        if mask.any():
            kin = norms[..., mask]
            blind |= np.any(kin <= DEAD_COLUMN * kin.max(axis=-1, keepdims=True), axis=-1)
    return blind


def check_identifiability(plan_b: np.ndarray, parameters, max_condition: float = MAX_CONDITION):
    """Raise unless one plan's information matrix is well enough conditioned; return cond(D M D).

    The conditioning is the eigenvalue ratio of B̃ᵀB̃ (B̃ the live columns of B, unit length), the
    quantity of :func:`information_condition_number`; its eigenvectors name what the plan cannot
    see.

    Args:
        plan_b: The plan's observation matrices, shape (m, 3, p) (or any (..., 3, p) of one plan).
        parameters: The parameter set of the columns.
        max_condition: Largest accepted condition number of the Jacobi-scaled information matrix.

    Raises:
        IdentifiabilityError: naming every parameter combination the plan cannot see (its
            :func:`dead_columns` and the near-null directions of the rest), with what to do about
            it; its ``combinations`` attribute holds their names.
    """
    params = parameter_set(parameters)
    p = len(params)
    plan_b = np.asarray(plan_b, dtype=float).reshape(-1, 3, p)
    dead = dead_columns(plan_b, params)
    live = unit_columns(plan_b)[0][:, ~dead]
    eig, vec = np.linalg.eigh(live.T @ live) if live.size else (np.ones(1), np.eye(1))
    top = eig[-1]
    weak = eig < top / max_condition
    cond = top / eig[0] if eig[0] > top * np.finfo(float).eps and not dead.any() else np.inf
    if not (np.any(dead) or np.any(weak)):
        return float(cond)
    combinations = [name for name, d in zip(params.names, dead, strict=True) if d]
    for i in np.flatnonzero(weak) if live.size else ():
        u = np.zeros(p)
        u[~dead] = vec[:, i]
        combinations.append(combination_name(u, params))
    error = IdentifiabilityError(
        f"the plan of {len(plan_b)} experiments cannot identify {', '.join(params.names)}: "
        f"its Jacobi-scaled information matrix has condition number {cond:.3g} (limit "
        f"{max_condition:.3g}); it does not see {'; '.join(combinations)}. Add poses (or loads) "
        f"that move the SMR through these parameters, or drop them from the parameter set"
    )
    error.combinations = tuple(combinations)
    error.conditioning = float(cond)
    raise error


def combination_name(u: np.ndarray, parameters: ParameterSet) -> str:
    """Name a direction in scaled parameter space, e.g. ``"0.71·theta6 − 0.71·d6"`` or ``"k1"``."""
    params = parameter_set(parameters)
    u = np.asarray(u, dtype=float)
    u = u / np.linalg.norm(u)
    order = [i for i in np.argsort(-np.abs(u)) if abs(u[i]) >= _SHOWN_COEFFICIENT]
    if u[order[0]] < 0:
        u = -u
    if len(order) == 1:
        return params.names[order[0]]
    terms = []
    for n, i in enumerate(order):
        sign = "" if n == 0 else (" + " if u[i] > 0 else " − ")
        value = abs(u[i]) if n else u[i]
        terms.append(f"{sign}{value:.2f}·{params.names[i]}")
    return "".join(terms)
