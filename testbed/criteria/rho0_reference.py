"""ρ0 and its gradient in the plain factor-then-solve form: the reference the optimised
:mod:`testbed.criteria.rho0` is tested against (to 1e-12) and benchmarked against
(``python -m testbed.bench criterion``).

The information matrix M = Σ BᵢᵀBᵢ is Jacobi-scaled and factorised, D M D = L Lᵀ
(:func:`testbed.estimator.information.scaled_cholesky`), and ρ0² = σ²/t ‖L⁻¹ D B0ᵀ‖_F² follows by a
separate solve; same shapes, units and ``inf`` for singular plans as :mod:`testbed.criteria.rho0`.
"""

from __future__ import annotations

import numpy as np

from testbed.estimator.information import information_matrix, scaled_cholesky


def rho0_mm_reference(plan_b: np.ndarray, test_b: np.ndarray, sigma_mm: float) -> np.ndarray:
    """ρ0 of plans (..., m, 3, p) at test poses (..., t, 3, p), shape (...), in [mm]."""
    return np.sqrt(rho0_squared_gradient_reference(plan_b, test_b, sigma_mm, gradient=False)[0])


def rho0_squared_gradient_reference(plan_b, test_b, sigma_mm: float, gradient: bool = True):
    """ρ0² [mm²] and, if ``gradient``, its gradients with respect to ``plan_b`` and ``test_b``
    (None otherwise), as :func:`testbed.criteria.rho0.rho0_squared_gradient` returns them."""
    plan_b = np.asarray(plan_b, dtype=float)
    test_b = np.asarray(test_b, dtype=float)
    p = plan_b.shape[-1]
    t = test_b.shape[-3]
    info = information_matrix(plan_b)
    batch = info.shape[:-2]
    scale, chol, ok = scaled_cholesky(info)
    test_rows = test_b.reshape(test_b.shape[:-3] + (3 * t, p))
    test_rows = np.broadcast_to(test_rows, batch + (3 * t, p)) * scale[..., None, :]
    x = np.linalg.solve(chol, np.swapaxes(test_rows, -1, -2))  # L X = D B0ᵀ
    value = np.where(ok, sigma_mm**2 / t * np.sum(x * x, axis=(-1, -2)), np.inf)
    if not gradient:
        return value, None, None
    minv_b0t = scale[..., :, None] * np.linalg.solve(np.swapaxes(chol, -1, -2), x)
    g = minv_b0t @ np.swapaxes(minv_b0t, -1, -2)
    d_plan = -2.0 * sigma_mm**2 / t * (plan_b @ g[..., None, :, :])
    d_test = 2.0 * sigma_mm**2 / t * np.swapaxes(minv_b0t, -1, -2).reshape(batch + (t, 3, p))
    okb = ok[..., None, None, None]
    return value, np.where(okb, d_plan, 0.0), np.where(okb, d_test, 0.0)
