"""The root mean square of Monte-Carlo error lengths and its confidence interval.

Confidence interval of the empirical ρ0. The error e of a trial is (to first order) Gaussian with a
3 x 3 covariance that is not isotropic, so ‖e‖² is a weighted sum of three χ²₁ variables, not a
χ²₃. We use Satterthwaite's approximation: ‖e‖² ≈ c χ²_ν with ν = 2 E(‖e‖²)² / Var(‖e‖²) estimated
from the trials (ν = 3 for an isotropic error, 1 when one direction dominates); the mean of N trials
is then c χ²_{Nν} / N, and the 95 % interval of ρ0² is [Nν ρ̂² / χ²_{0.975}(Nν), Nν ρ̂² / χ²_{0.025}(Nν)].
"""

from __future__ import annotations

import numpy as np
from scipy import stats


def rms_confidence_interval(errors_mm: np.ndarray, level: float = 0.95):
    """RMS of error lengths and its confidence interval (Satterthwaite χ², see the module).

    Args:
        errors_mm: Error lengths ‖eᵢ‖ of N trials, in [mm].
        level: Confidence level.

    Returns:
        ``(rms, low, high)`` in [mm].
    """
    sq = np.asarray(errors_mm, dtype=float) ** 2
    n = sq.size
    mean = float(np.mean(sq))
    var = float(np.var(sq, ddof=1))
    if mean == 0.0 or var == 0.0:
        return float(np.sqrt(mean)), float(np.sqrt(mean)), float(np.sqrt(mean))
    dof = n * 2.0 * mean**2 / var
    alpha = 1.0 - level
    low = dof * mean / stats.chi2.ppf(1.0 - alpha / 2.0, dof)
    high = dof * mean / stats.chi2.ppf(alpha / 2.0, dof)
    return float(np.sqrt(mean)), float(np.sqrt(low)), float(np.sqrt(high))
