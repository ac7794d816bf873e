"""Which criterion a plan is judged by: ρ0 of seed eq. 14, or one of the criteria registry.

All criteria are turned into values to MINIMISE (a criterion to maximise is negated), so that
planners rank plans the same way whatever they optimise.
"""

from __future__ import annotations

import numpy as np

from testbed import criteria
from testbed.errors import PlanningError

RHO0 = "rho0"


def _registry() -> dict:
    """The criteria module's registry (name -> entry), empty where it has none."""
    return dict(getattr(criteria, "CRITERIA", {}) or {})


def criterion_names() -> tuple[str, ...]:
    return (RHO0,) + tuple(name for name in _registry() if name != RHO0)


def check_criterion(name: str) -> None:
    """Raise a PlanningError naming the valid criteria if ``name`` is not one."""
    if name not in criterion_names():
        raise PlanningError(
            f"unknown criterion '{name}'; choose one of {', '.join(criterion_names())}"
        )


def criterion_values(name: str, plan_b: np.ndarray, test_b: np.ndarray, sigma_mm: float):
    """Values to minimise of plans ``plan_b`` (..., m, 3, p), shape (...).

    ρ0 is returned in [mm]; a registry criterion in its own unit, negated if it is maximised.
    """
    if name == RHO0:
        return criteria.rho0_mm(plan_b, test_b, sigma_mm)
    entry = _registry()[name]
    function, sense = _function_and_sense(entry)
    value = np.asarray(_call(function, plan_b, test_b, sigma_mm), dtype=float)
    value = np.where(np.isfinite(value), value, np.inf if sense == "min" else -np.inf)
    return value if sense == "min" else -value


def _function_and_sense(entry):
    """Accept the registry entry as a (function, "min"|"max") pair or an object with attributes."""
    if callable(entry):
        return entry, "min"
    if isinstance(entry, (tuple, list)):
        function, sense = entry[0], entry[1]
    else:
        function = getattr(entry, "function", None) or entry.fn
        sense = getattr(entry, "sense", None) or getattr(entry, "goal", "min")
    if isinstance(sense, bool):
        sense = "max" if sense else "min"
    sense = str(sense).lower()
    return function, ("max" if sense.startswith("max") else "min")


def _call(function, plan_b, test_b, sigma_mm):
    try:
        return function(plan_b, test_b=test_b, sigma_mm=sigma_mm)
    except TypeError:
        return function(plan_b)
