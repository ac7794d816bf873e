"""A scenario's parameter selection on a robot: the robot's own set, or the intent of a KR 270 set.

The scenario (:mod:`testbed.scenario.scenario`) names its parameters as text; on a robot they are
the robot's own set, or the intent of a KR 270 set, which :func:`testbed.resolution.resolve` makes
identifiable on it with the estimator's minimal set.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from testbed.errors import ParameterError
from testbed.robot.parameters import ParameterSet, parameter_set
from testbed.setting_values import refuse

if TYPE_CHECKING:  # the robot model imports MuJoCo; a scenario is read without it
    from testbed.robot.robot_model import RobotModel


def read_selection(key: str, selection: str, robot: RobotModel):
    """A scenario's parameter selection on ``robot``: ``(the robot's set, None)`` if the robot's
    space reads it, else ``(None, the KR 270's set)``, whose kinds are the scenario's intent.

    Raises:
        InputError: naming ``key``, when neither reads it.
    """
    try:
        return robot.parameter_set(selection), None
    except ParameterError as exc:
        not_robots = exc
    try:
        return None, parameter_set(selection)
    except ParameterError:
        refuse(key, selection, f"is not a parameter set of {robot.mjcf_path.name}: {not_robots}",
               "spell the names as listed")


def intent_of(intent: ParameterSet) -> tuple[bool, bool, bool, bool]:
    """What a KR 270 set asks for on another robot: ``(geometric, compliances, frames, masses)``,
    whether it holds the robot's geometry, compliances, the base frame's placement, and the
    weight's sag beyond the nominal masses (``k_mass``)."""
    frames = bool(intent.mask("frame").any())
    geometric = bool(len(intent.geometric)) and not intent.geometric.mask("frame").all()
    return geometric, bool(len(intent.compliances)), frames, bool(len(intent.masses))
