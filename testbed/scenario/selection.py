"""A scenario's parameter selection on a robot: read, reduced to the minimal set, or refused.

The scenario (:mod:`testbed.scenario.scenario`) names its parameters as text; on a robot they are
the robot's own set, or the intent of a KR 270 set made identifiable on it
(:func:`testbed.estimator.minimal_set.identifiable_set`). A set in which position measurements
cannot tell two parameters apart is refused unless the scenario asks for its minimal set.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from testbed.errors import ParameterError
from testbed.robot.parameters import ParameterSet, parameter_set
from testbed.setting_checks import refuse

if TYPE_CHECKING:  # the robot model imports MuJoCo; a scenario is read without it
    from testbed.robot.robot_model import RobotModel


def check_no_merged_pair(selection: str, params: ParameterSet, max_force_N: float,
                         robot: RobotModel) -> None:
    """Refuse a parameter set in which position measurements cannot tell some parameters apart.

    Raises:
        InputError: naming ``[scenario] parameters``, each merged pair and what to do.
    """
    from testbed.estimator.minimal_set import minimal_of

    merges = minimal_of(robot, params, max_force_N).merges
    if merges:
        refuse("[scenario] parameters", selection, f"keeps parameters that position "
               f"measurements cannot tell apart ({'; '.join(merges)})", "leave out the later "
               "parameter of each pair, or set [scenario] minimal_set = true to identify the "
               "minimal set")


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


def intent_of(intent: ParameterSet) -> tuple[bool, bool, bool]:
    """What a KR 270 set asks for on another robot: ``(geometric, compliances, frames)``, whether
    it holds the robot's geometry, compliances, and the base frame's placement."""
    frames = bool(intent.mask("frame").any())
    geometric = bool(len(intent.geometric)) and not intent.geometric.mask("frame").all()
    return geometric, bool(len(intent.compliances)), frames
