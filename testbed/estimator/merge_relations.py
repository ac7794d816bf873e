"""What a merged parameter stands for at a fit's estimate, not only at nominal.

The minimal set (:mod:`~testbed.estimator.minimal_set`) merges a dropped parameter d into kept
ones by the relation of their Jacobian columns at the nominal model, B_d = B_k β: a kept value
k̂ stands for k + β d (``d1 + base.z_mm``). That is first order. At the fit's estimate the columns
are those of the deviated model, tilted by the registration found and the deviations, and the
relation is B_d(X̂) = B(X̂) β̂ + misfit, with β̂ over every kept column: moving d by Δ is, for
the measurements, moving the kept parameters by β̂ Δ. Where β̂ differs from β the label is off by
(β̂ − β) d (the base's z, at a tilted registration, moves the base's x and y too); a misfit that
is not zero says the merge is not even a symmetry at the estimate (a 5 kg tool that d6 moves and
the SMR's z does not).

For a merge that is an exact symmetry linear in d (the base's z and d1 under any registration),
β̂ is the exact relation; for a curved one (the SMR's y and θ6, an arc about J6) it is the
relation's tangent at the estimate, exact to second order in the merged amount.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from testbed.estimator.estimator_model import EstimatorModel
from testbed.pose_set import PoseSet
from testbed.robot.parameters import ParameterSet

_SIGNIFICANT = 1e-9  # a misfit below this share of the dropped column is rounding
# Smallest share of a dropped column's motion (|β̂| on unit columns) that names a kept parameter
# the nominal relation leaves out: the base's x takes 0.5 % of its z at a 0.3° tilt, while a
# merge that the weight breaks spreads ~1e-5 over every parameter.
_ENTERS = 1e-3


@dataclass(frozen=True)
class MergeRelation:
    """How one dropped parameter moves the kept ones at an estimate, over some poses.

    Attributes:
        dropped: The dropped parameter's name.
        coefficients: β̂, by kept name, in [unit of the kept / unit of the dropped]: the kept
            values stand for k + β̂_k d.
        shares: |β̂| of the unit columns, by kept name: the share of d's motion each carries.
        misfit_mm: RMS over the poses' coordinates of B_d − B β̂, in [mm] per unit of d: 0 for
            a merge that is a symmetry at the estimate (a misfit below ``_SIGNIFICANT`` of the
            column is rounding).
    """

    dropped: str
    coefficients: dict[str, float]
    shares: dict[str, float]
    misfit_mm: float


def merge_relations(model: EstimatorModel, values: np.ndarray, dropped: tuple[str, ...],
                    experiments: PoseSet) -> tuple[MergeRelation, ...]:
    """The relation of each dropped parameter to the kept ones (``model``'s) at ``values``.

    Args:
        model: The model of the kept parameters (its frame and weight as fitted).
        values: Their values, shape (p,), e.g. the estimate (zeros: the nominal relation).
        dropped: The dropped parameters' names, held at 0.
        experiments: The poses (the fit's).
    """
    kept = model.parameters
    space = kept.space
    extended = ParameterSet(kept.specs + tuple(space.spec(name) for name in dropped), space)
    full = EstimatorModel(model.chain, extended, model.point, model.chunk, model.frame,
                          model.weight)
    x = np.zeros(len(extended))
    for name, value in zip(kept.names, values, strict=True):
        x[full.parameters.index(name)] = value
    _, jac = full.predict_with_jacobian(x, experiments.q_rad, experiments.wrench,
                                        experiments.target)
    columns = jac.reshape(-1, len(extended))
    order = [full.parameters.index(name) for name in kept.names]
    b = columns[:, order]
    norm = np.linalg.norm(b, axis=0)
    relations = []
    for name in dropped:
        column = columns[:, full.parameters.index(name)]
        scaled, *_ = np.linalg.lstsq(b / norm, column, rcond=None)
        share = scaled / max(np.linalg.norm(column), 1e-300)
        beta = scaled / norm
        misfit = column - b @ beta
        symmetric = np.linalg.norm(misfit) <= _SIGNIFICANT * np.linalg.norm(column)
        relations.append(MergeRelation(
            name, dict(zip(kept.names, beta.tolist(), strict=True)),
            dict(zip(kept.names, np.abs(share).tolist(), strict=True)),
            0.0 if symmetric else float(np.sqrt(np.mean(misfit**2)))))
    return tuple(relations)


def at_estimate(name: str, label: str, relations: tuple[MergeRelation, ...],
                listed: dict[str, tuple[str, ...]], unit_of) -> str:
    """The combination of kept parameter ``name``: its first-order ``label``, then what it stands
    for at the estimate, where a merged parameter enters it there: one the minimal set merged
    into it (``listed``: dropped name -> the kept ones), or one that carries at least ``_ENTERS``
    of a dropped parameter's motion (``"base.x_mm; first order, at this fit's estimate base.x_mm
    − 0.00498845·base.z_mm"``); with the misfit of a merge that is no symmetry there."""
    terms = [(r, r.coefficients[name]) for r in relations
             if name in listed.get(r.dropped, ()) or r.shares[name] >= _ENTERS]
    if not terms:
        return label
    parts = [f"{'+' if c > 0 else '−'} {abs(c):.6g}·{r.dropped}" for r, c in terms]
    text = f"{label}; first order, at this fit's estimate {name} {' '.join(parts)}"
    inexact = [f"{r.misfit_mm:.2g} mm per {unit_of(r.dropped)} of {r.dropped}"
               for r, _ in terms if r.misfit_mm > 0]
    return text + (f" (not a symmetry there: {', '.join(inexact)})" if inexact else "")
