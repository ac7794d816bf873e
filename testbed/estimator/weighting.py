"""Measurements weighted by their covariance: the whitened observation matrices W B.

A measurement i with covariance Σᵢ enters identification and the criteria through Wᵢ = Σᵢ^(-1/2)
(:class:`~testbed.scenario.tracker.TrackerNoise`): least squares on W r and W B is the weighted
fit, Σ (WᵢBᵢ)ᵀ(WᵢBᵢ) = Σ Bᵢᵀ Σᵢ⁻¹ Bᵢ its information matrix, and ρ0 (Wu et al. eq. 14) becomes

    ρ0² = trace(B₀ (Σ Bᵢᵀ Σᵢ⁻¹ Bᵢ)⁻¹ B₀ᵀ)   (docs/cell.md, "Weighted criterion"),

which is what the criteria compute from W B with σ = 1. With the isotropic model, W = I/σ: every
function here then leaves B alone and the criteria keep σ, so the paper's scenarios compute
exactly what they always did.

The weights need the beam from the tracker head to the SMR. The estimator knows the head's nominal
place only; the planners put the SMR where the nominal model does, identification where it was
measured. Σ changes by 3 µm/m of range, so neither approximation moves the weights measurably.
"""

from __future__ import annotations

import numpy as np

from testbed.scenario.tracker import TrackerNoise


def whitening_at(noise: TrackerNoise, beam_mm: np.ndarray) -> np.ndarray | None:
    """W of measurements along beams (..., 3) [mm], or None for the isotropic model."""
    return None if noise.isotropic else noise.whitening(beam_mm)


def whiten(values: np.ndarray, weights: np.ndarray | None) -> np.ndarray:
    """W x of vectors (..., 3) or W B of matrices (..., 3, p); unchanged for None weights."""
    if weights is None:
        return values
    values = np.asarray(values, dtype=float)
    if values.ndim == weights.ndim - 1:
        return np.einsum("...ij,...j->...i", weights, values)
    return weights @ values


def criterion_sigma_mm(noise: TrackerNoise) -> float:
    """The σ the criteria take with whitened matrices: the isotropic σ, else 1 (already in W)."""
    return noise.sigma_mm if noise.isotropic else 1.0


def describe(noise: TrackerNoise) -> str:
    """The error model in words, for reports."""
    if noise.isotropic:
        return f"isotropic, sigma = {noise.sigma_mm:g} mm per coordinate"
    (ra, rb), (ta, tb) = noise.range_mm, noise.transverse_mm
    return (f"range-dependent: sigma_range = {1e3 * ra:g} um + {1e3 * rb:g} um/m, "
            f"sigma_transverse = {1e3 * ta:g} um + {1e3 * tb:g} um/m")
