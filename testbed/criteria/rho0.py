"""ρ0, the expected position error at the test pose(s) after compensation (Wu et al. eq. 14).

Every function takes the plan's observation matrices ``plan_b`` of shape (..., m, 3, p) — m
experiments, 3 measured coordinates, p parameters — and the test poses' ``test_b`` (..., t, 3, p),
and returns one value per plan, shape (...). A plan that cannot identify its parameters (singular
information matrix) scores ``inf``, so that planners simply rank it last.

Singular plans are screened on the Jacobi-scaled information matrix, as
:func:`testbed.estimator.information.scaled_cholesky` does: parameters in mm, rad and rad/(N*m)
differ by ten orders of magnitude, and ρ0 does not depend on the scaling. The test poses' rows border
the matrix, so that a single batched Cholesky factorisation per plan yields ρ0 (a triangular
solve and the allocations around it cost as much as the factorisation for p ≈ 10-30);
:mod:`testbed.criteria.rho0_reference` keeps the factor-then-solve form it is checked against.
"""

from __future__ import annotations

import numpy as np

from testbed.estimator.information import SINGULAR_EIGENVALUE, scaled_cholesky

_BORDER = 1e150  # K of the bordered factorisation: far above any ‖X‖², far from overflow
# An updated ρ0² below this fraction of the rest of the plan's is recomputed in full: the update
# subtracts, and loses up to the ratio of the two in relative precision
_CANCELLATION = 0.1
_DOMINANT = 100.0  # ... and so is ρ0² of a candidate with ‖Z‖_F² above this (cond(S) ≤ 1 + ‖Z‖²)


def rho0_mm(plan_b: np.ndarray, test_b: np.ndarray, sigma_mm: float) -> np.ndarray:
    """Expected position error after compensation at the test pose(s), Wu et al. eq. 14, in [mm].

    ρ0² = σ² tr(B0 M⁻¹ B0ᵀ); for several test poses (``test_b`` of shape (..., t, 3, p)) the mean of
    their ρ0².
    """
    return np.sqrt(rho0_squared(plan_b, test_b, sigma_mm))


def rho0_squared(plan_b: np.ndarray, test_b: np.ndarray, sigma_mm: float) -> np.ndarray:
    """ρ0² of :func:`rho0_mm`, in [mm²]."""
    value, _, _ = _rho0_parts(plan_b, test_b, sigma_mm, gradient=False)
    return value


def rho0_squared_gradient(plan_b: np.ndarray, test_b: np.ndarray, sigma_mm: float):
    """ρ0² and its gradients with respect to the plan's and the test poses' matrices.

    With M = Σ BᵢᵀBᵢ and G = M⁻¹ B0ᵀ B0 M⁻¹: dρ0²/dBᵢ = -2 σ²/t Bᵢ G and dρ0²/dB0 = 2 σ²/t B0 M⁻¹.

    Returns:
        ``(rho0², d/d plan_b, d/d test_b)``, of shapes (...), (..., m, 3, p), (..., t, 3, p).
        Singular plans have value ``inf`` and zero gradients.
    """
    return _rho0_parts(plan_b, test_b, sigma_mm, gradient=True)


def rho0_mm_one_replaced(plan_b, position: int, candidates_b, test_b, sigma_mm: float):
    """ρ0 [mm] of one plan with its experiment ``position`` replaced by each of many candidates,
    by a rank-r update of the rest of the plan (an exchange algorithm's sweep).

    With M_r = Σ_{i≠position} BᵢᵀBᵢ = D⁻¹ L Lᵀ D⁻¹ (Jacobi-scaled Cholesky) and, for a candidate
    B_c, Z = L⁻¹ D B_cᵀ, X = L⁻¹ D B0ᵀ, S = I + ZᵀZ and U = ZᵀX, the Woodbury identity gives
    ρ0² = σ²/t (‖X‖_F² − tr(Uᵀ S⁻¹ U)): one factorisation per position, then per candidate
    products of r rows instead of a new information matrix and its factorisation. Candidates
    the update cannot give to round-off, whose ρ0² falls below ``_CANCELLATION`` of the rest's
    or whose ‖Z‖_F² (the information they add, relative to the rest's) exceeds ``_DOMINANT``,
    are evaluated in full.

    Args:
        plan_b: The plan's observation matrices, shape (m, r, p).
        position: The experiment replaced, 0 … m-1.
        candidates_b: The candidates' observation matrices, shape (C, r, p).
        test_b: The test poses' matrices, shape (t, 3, p).
        sigma_mm: σ [mm] (1 for whitened matrices).

    Returns:
        ρ0 of the C plans, shape (C,), or None when the rest of the plan is singular (the
        update does not apply; evaluate the plans in full).
    """
    from scipy.linalg import solve_triangular

    plan_b = np.asarray(plan_b, dtype=float)
    candidates_b = np.asarray(candidates_b, dtype=float)
    m, r, p = plan_b.shape
    t = test_b.shape[-3]
    rest = np.delete(plan_b, position, axis=0).reshape(-1, p)
    scale, chol, ok = scaled_cholesky(rest.T @ rest)
    if not ok:
        return None
    x = solve_triangular(chol, (np.reshape(test_b, (3 * t, p)) * scale).T, lower=True)
    z = solve_triangular(chol, (candidates_b.reshape(-1, p) * scale).T, lower=True).T
    u = (z @ x).reshape(-1, r, 3 * t)  # one product for every candidate's U
    z = z.reshape(-1, r, p)  # Zᵀ of each candidate
    s = np.eye(r) + z @ np.swapaxes(z, -1, -2)  # (C, r, r), ≥ I
    rest_value = np.sum(x * x)
    value = rest_value - np.einsum("cij,cij->c", u, np.linalg.solve(s, u))
    # S is as ill-conditioned as 1 + ‖Z‖², for a candidate that sees a direction the rest hardly does
    unsure = np.flatnonzero((value < _CANCELLATION * rest_value)
                            | (np.einsum("cij,cij->c", z, z) > _DOMINANT))
    if unsure.size:
        plans = np.broadcast_to(plan_b, (unsure.size, m, r, p)).copy()
        plans[:, position] = candidates_b[unsure]
        value[unsure] = rho0_squared(plans, test_b, 1.0) * t
    return np.sqrt(sigma_mm**2 / t * value)


def _rho0_parts(plan_b, test_b, sigma_mm, gradient):
    plan_b = np.asarray(plan_b, dtype=float)
    test_b = np.asarray(test_b, dtype=float)
    p, t = plan_b.shape[-1], test_b.shape[-3]
    chol, _, ok = _bordered_factor(plan_b, test_b.reshape(test_b.shape[:-3] + (3 * t, p)))
    x = chol[..., p:, :p]  # Xᵀ = B0 L⁻ᵀ, shape (..., 3t, p): ρ0² = σ²/t ‖X‖_F²
    value = sigma_mm**2 / t * np.einsum("...ij,...ij->...", x, x)
    value = np.where(ok, value, np.inf)
    if not gradient:
        return value, None, None
    # Y = M⁻¹ B0ᵀ = L⁻ᵀ X, shape (..., p, 3t); Bᵢ G = (Bᵢ Y) Yᵀ costs 3t/p of Bᵢ (Y Yᵀ)
    y = np.linalg.solve(np.swapaxes(chol[..., :p, :p], -1, -2), np.swapaxes(x, -1, -2))
    y_t = np.swapaxes(y, -1, -2)
    rows = plan_b.reshape(plan_b.shape[:-3] + (-1, p))
    d_plan = ((-2.0 * sigma_mm**2 / t) * ((rows @ y) @ y_t)).reshape(plan_b.shape)
    d_test = (2.0 * sigma_mm**2 / t) * y_t.reshape(value.shape + (t, 3, p))
    if np.all(ok):
        return value, d_plan, d_test
    okb = ok[..., None, None, None]
    return value, np.where(okb, d_plan, 0.0), np.where(okb, d_test, 0.0)


def _bordered_factor(plan_b, test_rows):
    """The Cholesky factor of the bordered matrix [[M, B0ᵀ], [B0, K I]], the plans' Jacobi
    scaling D = diag(M)^-1/2 and which plans are invertible (the screen of ``scaled_cholesky``).

    Its leading block is the factor L of M and its lower-left block is Xᵀ with X = L⁻¹ B0ᵀ, so one
    factorisation gives ρ0 = σ ‖X‖_F / √t without a triangular solve. K only has to exceed ‖X‖²,
    which it does by a hundred orders of magnitude for any plan that passes the screen.
    Cholesky's rounding errors do not depend on a diagonal scaling of the matrix (van der Sluis
    1969; Higham 2002, Sec. 10.1), so M is factorised as it is, and D L, the factor of D M D, is
    only needed for the screen: its pivots are D_j L_jj. Where the screen is not conclusive, the
    eigenvalues of D M D decide, as in ``scaled_cholesky``.

    Args:
        plan_b: The plans' observation matrices, shape (..., m, 3, p).
        test_rows: The test poses' stacked rows B0, shape (..., 3t, p).

    Returns:
        ``(factor, D, ok)`` of shapes (..., p + 3t, p + 3t), (..., p) and (...).
    """
    p, k = plan_b.shape[-1], test_rows.shape[-2]
    rows = plan_b.reshape(plan_b.shape[:-3] + (-1, p))
    bordered = np.empty(rows.shape[:-2] + (p + k, p + k))
    info = bordered[..., :p, :p]
    np.matmul(np.swapaxes(rows, -1, -2), rows, out=info)
    bordered[..., p:, :p] = test_rows  # numpy's Cholesky reads the lower triangle only
    bordered[..., p:, p:] = _BORDER * np.eye(k)
    diag = np.diagonal(info, axis1=-2, axis2=-1).copy()
    ok = np.all(diag > 0, axis=-1)
    scale = 1.0 / np.sqrt(np.where(diag > 0, diag, 1.0))
    if not np.all(ok):
        info[~ok] = np.eye(p)
    try:
        chol = np.linalg.cholesky(bordered)
        pivots = np.diagonal(chol[..., :p, :p], axis1=-2, axis2=-1) * scale
        if not np.any((np.min(pivots, axis=-1) ** 2 < SINGULAR_EIGENVALUE) & ok):
            return chol, scale, ok
    except np.linalg.LinAlgError:
        pass
    scaled = info * scale[..., :, None] * scale[..., None, :]
    ok = ok & (np.linalg.eigvalsh(scaled)[..., 0] > SINGULAR_EIGENVALUE)
    info[~ok] = np.eye(p)
    return np.linalg.cholesky(bordered), scale, ok
