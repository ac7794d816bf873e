"""The calibration tool's mass: a point mass fixed in the tool frame (docs/cell.md, "Calibration
tool mass").

The model file's tool body carries an estimate made for the paper's gravity-free scenarios
(3.5 kg in the KR 270's ``tool0``); the cell's number is 5 kg at the SMR holder. A
:class:`ToolMass` *replaces* the mass of the file's tool body, in the truth (MuJoCo) and in the
estimator (pinocchio) alike; a file whose SMR sits on the last link itself has no tool body to
replace and is refused (:func:`check_tool_body`).

**Assumption** (docs/cell.md): the 5 kg act at the SMR holder, i.e. at the nominal SMR centre of
the file's ``smr`` site. A point mass has no rotational inertia; the truth keeps the file's
inertia of the tool body, which moves no static pose (only how fast the physics settle comes to
rest).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from testbed.errors import InputError, ModelFileError
from testbed.robot.model_file import SMR_SITE
from testbed.robot.robot_model import RobotModel

CALIBRATION_TOOL_KG = 5.0  # docs/cell.md, "Calibration tool mass" (an assumption of the cell)


@dataclass(frozen=True)
class ToolMass:
    """A point mass bolted to the flange.

    Attributes:
        mass_kg: Its mass, in [kg], > 0.
        position_mm: Its centre in the tool frame (the frame of the body that carries the
            ``smr`` site, ``tool0`` for the KR 270), shape (3,), in [mm].
    """

    mass_kg: float
    position_mm: tuple[float, float, float]

    def __post_init__(self) -> None:
        position = tuple(float(x) for x in np.asarray(self.position_mm, dtype=float).reshape(-1))
        if len(position) != 3 or not np.all(np.isfinite(position)):
            raise InputError(f"a tool mass's position_mm is 3 finite numbers in [mm] in the tool "
                             f"frame, got {self.position_mm!r}")
        if not (np.isfinite(self.mass_kg) and self.mass_kg > 0):
            raise InputError(f"a tool mass must be a positive number of [kg], got {self.mass_kg!r}; "
                             f"for no tool mass pass no ToolMass")
        object.__setattr__(self, "mass_kg", float(self.mass_kg))
        object.__setattr__(self, "position_mm", position)


def calibration_tool(robot: RobotModel, mass_kg: float = CALIBRATION_TOOL_KG) -> ToolMass:
    """The cell's calibration tool: ``mass_kg`` at the robot file's nominal SMR centre."""
    site = robot.spec().site(SMR_SITE)
    return ToolMass(mass_kg, tuple(1000.0 * np.asarray(site.pos, dtype=float)))


def check_tool_body(robot: RobotModel) -> None:
    """Refuse a robot whose SMR sits on the last link: it has no tool body to replace."""
    if not robot.tool_parent_body:
        raise ModelFileError(
            f"{robot.mjcf_path}: the smr site is on the last link {robot.tool_body}, so there is "
            f"no tool body whose mass a tool mass could replace; put the site on a body without a "
            f"joint fixed to the last link (menagerie's tool0), carrying the tool's mass"
        )
