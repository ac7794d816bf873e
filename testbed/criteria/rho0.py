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

from testbed.estimator.information import SINGULAR_EIGENVALUE

_BORDER = 1e150  # K of the bordered factorisation: far above any ‖X‖², far from overflow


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
