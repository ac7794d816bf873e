"""Build a planner from its name and a settings table (``[plan.settings]`` of a campaign)."""

from __future__ import annotations

import dataclasses

from testbed.errors import InputError
from testbed.planning.planners import Planner, Repetition, get_planner


def build_planner(name: str, settings: dict, repeat: int = 1) -> Planner:
    """The planner ``name`` with ``settings`` over its defaults (nested tables for nested settings).

    Raises:
        PlanningError: an unknown planner (the message lists the planners).
        InputError: an unknown setting (the message lists the valid ones) or a repeat below 1.
    """
    cls = get_planner(name)
    if cls is Repetition:
        raise InputError("choose the repetition factor with repeat = K and a planner for the m/K poses")
    planner = _replace(cls(), settings, f"[plan.settings] of {name}")
    if repeat < 1:
        raise InputError(f"repeat must be >= 1, got {repeat}")
    return Repetition(repeat, planner) if repeat > 1 else planner


def planner_settings(planner: Planner) -> dict:
    """The settings of a planner as a plain table (the inverse of :func:`build_planner`)."""
    return dataclasses.asdict(planner)


def _replace(obj, settings: dict, where: str):
    fields = {f.name: f for f in dataclasses.fields(obj)}
    changes = {}
    for key, value in settings.items():
        if key not in fields:
            raise InputError(f"{where}: unknown setting '{key}'; valid settings are {', '.join(fields)}")
        current = getattr(obj, key)
        if dataclasses.is_dataclass(current):
            if not isinstance(value, dict):
                keys = ", ".join(f.name for f in dataclasses.fields(current))
                raise InputError(f"{where}: '{key}' is a table of {keys}")
            value = _replace(current, value, f"{where}.{key}")
        elif isinstance(current, bool) != isinstance(value, bool) or (
            isinstance(current, int | float) and not isinstance(value, int | float)
        ):
            raise InputError(f"{where}: '{key}' must be like {current!r}, got {value!r}")
        changes[key] = type(current)(value) if isinstance(current, float) else value
    return dataclasses.replace(obj, **changes)
