"""The model's error at a new pose, beyond the tracker's noise, measured by held-out poses.

A model that lacks some of the truth (a gear's transmission error, a mass it has wrong) errs at
every pose by an amount no parameter takes up. A fit's covariance, even scaled by σ̂, speaks of
the *estimate*: J Σ Jᵀ is how far a repeated campaign's prediction would scatter, not how far the
model's prediction lies from where the SMR really is. At a new pose that distance has, per
coordinate, the variance

    J Σ Jᵀ_cc + τ²,

τ² the variance of the model's own error at a pose the fit did not see. The held-out poses
measure it: a held-out residual r_ic = measured − predicted has the variance σ² Σ_i,cc (the
tracker's noise as stated) + J_i Σ J_iᵀ_cc + τ², so that

    τ² = max(0, mean(r_ic²) − mean(σ² Σ_i,cc) − mean(J_i Σ J_iᵀ_cc)),

the mean over the 3n coordinates of the held-out rows of *new* poses (a row whose pose the fit
saw through another target or a repeat is left out: the fit has taken up part of that pose's own
error, and its residual understates the one at a new pose). One number for the three coordinates:
the split of the held-out error between x, y and z follows where the held-out rows lie in the
measurements' frame (the sweeps' errors lie along their arcs), not a property of a new pose, and
one number is three times better determined. Its relative spread is about 1/√(2 N) for N
independent coordinates: the three SMRs of one pose share its error, so N is nearer three per
held-out pose than nine.

What ``predict`` assumes with it: its poses are like the held-out ones (drawn from the same
workspace, by the same kind of motion), so their model error has the variance the held-out
poses showed; a check by folds that holds out whole poses (``identify --folds K``) measures it
on the rows of every kind the campaign has.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from testbed.errors import InputError


@dataclass(frozen=True)
class ModelError:
    """τ, the std of the model's error per coordinate at a new pose, and where it was measured.

    Attributes:
        std_mm: τ, in [mm], ≥ 0.
        source: The held-out check that measured it, in words (which check, how many folds and
            held-out rows of new poses).
    """

    std_mm: float
    source: str

    def __post_init__(self) -> None:
        std = float(self.std_mm)
        if not (np.isfinite(std) and std >= 0):
            raise InputError(f"a model error is a std in mm, finite and >= 0, not "
                             f"{self.std_mm!r}")
        if not str(self.source).strip():
            raise InputError("a model error names the held-out check that measured it")
        object.__setattr__(self, "std_mm", std)

    def covariance_mm2(self) -> np.ndarray:
        """τ² I, shape (3, 3), in [mm²]: the same in any frame, the variance being isotropic."""
        return np.eye(3) * self.std_mm**2


def model_error_variance_mm2(residuals_mm: np.ndarray, noise_mm2: np.ndarray,
                             estimate_mm2: np.ndarray) -> float:
    """τ² of the module from held-out rows of new poses.

    Args:
        residuals_mm: r, shape (n, 3), [mm].
        noise_mm2: The tracker's noise as stated at each row, σ² Σ_i, shape (n, 3, 3), [mm²].
        estimate_mm2: The estimate's error at each row, J_i Σ J_iᵀ, shape (n, 3, 3), [mm²].

    Returns:
        τ² ≥ 0, in [mm²] (0 when the residuals are no larger than noise and estimate explain).
    """
    def diagonal(c):
        return np.diagonal(c, axis1=1, axis2=2)

    excess = np.mean(residuals_mm**2) - np.mean(diagonal(noise_mm2)) - np.mean(
        diagonal(estimate_mm2))
    return float(max(excess, 0.0))
