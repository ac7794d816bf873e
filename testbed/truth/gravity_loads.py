"""What the truth adds under gravity: the calibration tool's mass and the A2 weight compensator.

Both are edits of the simulated robot's ``MjSpec`` (docs/cell.md, "Weight compensator",
"Calibration tool mass"), so that MuJoCo itself simulates them, in the static solve and in the
physics settle alike:

- the tool (:class:`~testbed.robot.tool_mass.ToolMass`) replaces the mass and the centre of mass
  of the file's tool body (its rotational inertia, which moves no static pose, is kept);
- the compensator (:class:`~testbed.robot.compensator.WeightCompensator`), a linear torsion
  spring, is MuJoCo's own joint spring: ``stiffness`` = -c and ``springref`` = its neutral angle
  plus the joint's ``ref``, since MuJoCo's spring acts on ``qpos - springref`` while the
  compensator acts on the true angle ``qpos - ref`` between the two links
  (:mod:`testbed.robot.perturbation`). MuJoCo reports it in ``qfrc_spring``.

They act only with gravity on: without it the links weigh nothing, and a compensator sized for
their weight would push the arm with nothing to balance. A truth drawn from a scenario with
``[truth] gravity = true`` carries both, with the cell's numbers (:func:`cell_loads`).

A truth may also weigh more or less than the masses the estimator knows (``mass_scale``: the
study of masses estimated wrongly). The scale multiplies MuJoCo's gravity vector: a body's weight
is m γ, so for the statics this is every body's mass, the links' and the tool's, times the scale,
for any model file whichever way it states its masses (inertials or geom densities), while the
compensator, a spring, keeps its law. The inertias stay, which moves no rest state (only how fast
the physics settle reaches it).
"""

from __future__ import annotations

from dataclasses import dataclass

import mujoco
import numpy as np

from testbed.errors import InputError
from testbed.robot.compensator import WeightCompensator, robot_compensator
from testbed.robot.robot_model import RobotModel
from testbed.robot.tool_mass import ToolMass, calibration_tool, check_tool_body


@dataclass(frozen=True)
class GravityLoads:
    """The truth's weights beyond the file's links.

    Attributes:
        tool: The calibration tool's mass, or None for the file's tool body.
        compensator: The weight compensator, or None for none.
        mass_scale: The factor on the weight of every body, the links' and the tool's, > 0
            (1: the masses of the file and of the tool as stated).
    """

    tool: ToolMass | None = None
    compensator: WeightCompensator | None = None
    mass_scale: float = 1.0

    def __post_init__(self) -> None:
        if isinstance(self.mass_scale, bool) or not (np.isfinite(self.mass_scale)
                                                     and self.mass_scale > 0):
            raise InputError(f"a truth's mass_scale is a positive factor on its masses (1 for "
                             f"the stated ones, 1.1 for 10 % heavier), got {self.mass_scale!r}")


def cell_loads(truth, robot: RobotModel) -> GravityLoads | None:
    """What a true robot (a :class:`~testbed.truth.true_robot.TrueRobot`) weighs beyond its links
    in the cell: the 5 kg calibration tool and the robot's compensator (the KR 270's A2 spring,
    share 0.5) under gravity; None without gravity."""
    if not truth.gravity:
        return None
    return GravityLoads(calibration_tool(robot), robot_compensator(robot))


def add_gravity_loads(spec: mujoco.MjSpec, loads: GravityLoads, robot: RobotModel) -> None:
    """Edit a (perturbed) specification of the robot in place to carry the tool and the spring,
    and to weigh ``loads.mass_scale`` times its masses."""
    spec.option.gravity = loads.mass_scale * np.asarray(spec.option.gravity, dtype=float)
    if loads.tool is not None:
        check_tool_body(robot)
        body = spec.body(robot.tool_body)
        body.explicitinertial = True
        body.mass = loads.tool.mass_kg
        body.ipos = np.asarray(loads.tool.position_mm) / 1000.0
    if loads.compensator is not None:
        compensator = loads.compensator
        joint = spec.joint(robot.joint_names[compensator.joint])
        joint.stiffness = [-compensator.rate_Nm_per_rad, 0.0, 0.0]
        joint.springref = compensator.neutral_rad + joint.ref
