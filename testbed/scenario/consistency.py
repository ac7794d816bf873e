"""Checks of a scenario against a robot: the test conditions, the robot's rating, the loads it needs.

:func:`testbed.resolution.resolve` runs them on the values the scenario resolves to on the robot.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from testbed.setting_values import check_real, refuse

if TYPE_CHECKING:  # the robot model imports MuJoCo; a scenario is read without it
    from testbed.robot.parameters import ParameterSet
    from testbed.robot.robot_model import RobotModel
    from testbed.scenario.constraints import Constraints
    from testbed.scenario.scenario import Scenario

TEST_KEYS = ("[scenario] test_pose_deg", "[scenario] test_force_N")


def check_test_conditions(q_rad: np.ndarray, force_N: np.ndarray, constraints: Constraints,
                          robot: RobotModel, keys: tuple[str, str] = TEST_KEYS) -> None:
    """Refuse test poses outside the joint limits and test forces above C2's ``max_force_N``.

    Args:
        q_rad: Test poses, shape (t, n), in [rad].
        force_N: Their forces, shape (t, 3), in [N].
        keys: How the user names the poses (in [deg]) and the forces, for messages.
    """
    outside = (q_rad < robot.lower_rad) | (q_rad > robot.upper_rad) | ~np.isfinite(q_rad)
    if outside.any():
        pose, joint = np.argwhere(outside)[0]
        unit = "mm" if robot.prismatic[joint] else "deg"
        pose_values, low, high = robot.to_table_units(
            np.stack([q_rad[pose], robot.lower_rad, robot.upper_rad]))
        refuse(keys[0], pose_values, f"puts joint {robot.joint_names[joint]} at "
               f"{pose_values[joint]:g} {unit}, outside its range [{low[joint]:g}, {high[joint]:g}] "
               f"{unit} ({robot.mjcf_path.name})", "move it inside the range")
    outside = robot.controller_range_violation(q_rad)
    if outside is not None:  # the model file's controller range (a limit on the controller's angles)
        pose, problem = outside
        refuse(keys[0], robot.to_table_units(q_rad[pose]), f"(model angles): {problem}",
               "move it inside the controller's range")
    for force in force_N:
        _check_force(keys[1], force, constraints.max_force_N, "C2, [constraints] max_force_N",
                    "lower the force, or raise [constraints] max_force_N (at most the rating)")


def check_rating(robot: RobotModel, max_force_N: float, cell_max_force_N: float,
                 test_force_N: np.ndarray) -> None:
    """Refuse forces of the scenario and of C2 above the robot's rated force (if the file gives it)."""
    rating = robot.rated_force_N
    if rating is None:
        return
    fix = f"{robot.mjcf_path.name} is rated for {rating:g} N (its testbed:rated_force_N)"
    check_real("[scenario] max_force_N", max_force_N, 0.0, rating, unit="N",
               fix=f"{fix}; 0 means no loads")
    check_real("[constraints] max_force_N", cell_max_force_N, 0.0, rating, unit="N",
               fix=f"{fix}; 0 allows no load")
    _check_force("[scenario] test_force_N", test_force_N, rating, "the robot's rating",
                f"lower the force: {fix}")


def check_compliances_loaded(max_force_N: float, params: ParameterSet, selection: str,
                             weighs: bool = False) -> None:
    """Refuse identified compliances (of ``params``, the set ``selection`` names) that neither a
    load nor the model's weight (``weighs``: ``[model] gravity``) makes visible."""
    if max_force_N == 0 and not weighs and params.mask("compliance").any():
        refuse("[scenario] max_force_N", 0, f"allows no load, but parameters = '{selection}' "
               f"include compliances ({', '.join(params.compliances.names)}), which without the "
               f"arm's weight in the model only loaded experiments identify",
               "allow loads, set [model] gravity = true, or drop the compliances")


def check_masses_weighed(params: ParameterSet, selection: str, weighs: bool) -> None:
    """Refuse ``k_mass`` parameters (of ``params``, the set ``selection`` names) in a model without
    the arm's weight (``weighs``: ``[model] gravity``): they scale the weight's sag, and a
    weightless model has none."""
    if not weighs and params.mask("mass").any():
        refuse("[scenario] parameters", selection, f"identify how the arm's weight sags the "
               f"joints beyond the nominal masses ({', '.join(params.masses.names)}), but "
               f"[model] gravity = false leaves the weight out of the model",
               "set [model] gravity = true, or drop 'mass' from the parameters")


def _check_force(key: str, force_N: np.ndarray, limit_N: float, limit: str, fix: str) -> None:
    """Refuse a force vector whose magnitude exceeds ``limit_N`` (named ``limit``)."""
    magnitude = float(np.linalg.norm(force_N))
    if magnitude > limit_N:
        refuse(key, force_N, f"has |F| = {magnitude:g} N, above {limit} ({limit_N:g} N)", fix)


def check_loads_allowed(scenario: Scenario, constraints: Constraints,
                        parameters: ParameterSet) -> None:
    """Refuse C2 forbidding loads (``max_force_N = 0``) that the scenario needs, identifying
    ``parameters`` (its set on the robot)."""
    if constraints.max_force_N > 0 or not scenario.loaded:
        return
    compliances = parameters.compliances.names
    needs = [why for why, needed in (
        ("requires a load on every experiment (loads_required = true)", scenario.loads_required),
        (f"identifies compliances ({', '.join(compliances)}), which without the arm's weight in "
         f"the model only loaded experiments identify",
         bool(compliances) and not scenario.model.gravity)) if needed]
    if needs:
        refuse("[constraints] max_force_N", 0, f"allows no load, but scenario '{scenario.name}' "
               f"{' and '.join(needs)}", "allow loads in the work cell, or choose a scenario without them")
