"""What a calibrated model file says about itself: where it comes from and how to use it.

The header comment of both formats: the robot file and the identification it comes from, that its
joint values are the model's angles (not the controller's), what was applied, the joint stiffness
(a URDF has no element for it, so this comment and one on each joint are where a ROS user finds
it), the arm's weight and the tracker's placement.
"""

from __future__ import annotations

import numpy as np

from testbed.calibrated_model.calibrated_robot import CalibratedRobot
from testbed.estimator.identified_model_file import robot_sha256


def provenance_lines(robot: CalibratedRobot, file_format: str) -> list[str]:
    """The header comment's lines for ``file_format`` (``"MJCF"`` or ``"URDF"``); none holds
    ``--``, which an XML comment may not."""
    model, identified = robot.robot, robot.identified
    lines = [
        f"The calibrated {model.mjcf_path.name} (SHA-256 {robot_sha256(model.mjcf_path)}) as "
        f"identified in scenario '{identified.scenario}' ({len(identified.parameters)} "
        f"parameters), written by the testbed's export-model command. Lengths in [m], angles "
        f"in [rad].",
        "",
        "JOINT VALUES ARE THE MODEL'S ANGLES, NOT THE CONTROLLER'S: " + _angles(robot),
        "",
        "Applied: " + _applied(robot),
    ]
    if identified.merged:
        lines.append("Held at nominal, merged into identified parameters: " + ", ".join(
            f"{name} into {into}" for name, into in identified.merged) + ".")
    if identified.unseen:
        lines.append("Held at nominal, seen by no measurement: " + ", ".join(identified.unseen)
                     + ".")
    lines += ["", "Joint stiffness [N*m/rad] ([N/m] for a slide), 1/k of the identified "
              "compliance k; inf: held rigid (its compliance not identified):",
              "  " + ", ".join(f"{name} {_stiffness(s)}"
                               for name, s in zip(model.joint_names, robot.stiffness_Nm_per_rad,
                                                  strict=True)) + "."]
    lines += [f"  {sentence}." for sentence in robot.held_rigid]
    if file_format == "MJCF":
        lines.append("Here the gain kp of each joint's position actuator (ctrl: the commanded "
                     "model angle; the actuator holds kp (ctrl - q)) and testbed:stiffness_Nm_per_rad; "
                     "a rigid joint's actuator keeps the original file's gain, a servo.")
    else:
        lines.append("URDF has no stiffness element: it is stated here and in a comment inside "
                     "each joint (testbed:stiffness_Nm_per_rad); the spring holds "
                     "stiffness (q_command - q) at the joint.")
    lines += ["", _weight(robot, file_format), "", _tracker(robot, file_format)]
    return [line.replace("--", "- -") for line in lines]


def _stiffness(value: float) -> str:
    return "inf" if not np.isfinite(value) else repr(float(value))


def _angles(robot: CalibratedRobot) -> str:
    model = robot.robot
    common = ("at joint values q this file puts the targets where the identified model puts "
              "them at model angles q (identified.csv's plans and measurements hold the "
              "controller's angles q_c")
    if model.controller is None:
        return common + "; this robot's controller shows the model's angles, q = q_c)."
    coupling = np.round(model.controller.coupling, 12).tolist()
    offset = model.controller.offset.tolist()
    return (common + f"; q = C q_c + o with C = {coupling} and o = {offset} [rad], the original "
            f"file's testbed:controller_coupling and testbed:controller_offset_deg).")


def _applied(robot: CalibratedRobot) -> str:
    identified, model = robot.identified, robot.robot
    parts = []
    if robot.moved_bodies:
        parts.append("the identified placements of the bodies " + ", ".join(robot.moved_bodies))
    offsets = [model.joint_names[s.index] for s in identified.parameters.specs
               if s.kind == "offset"]
    if offsets:
        parts.append("the zero offsets of " + ", ".join(offsets) + ", baked into their links "
                     "(each turned by its offset about its joint's axis through the anchor, or "
                     "moved along a slide's axis)")
    if robot.moved_sites:
        parts.append("the identified positions of the target sites " + ", ".join(robot.moved_sites))
    if not parts:
        return "no geometric deviation (the identified parameters are compliances or the base's placement)."
    return "; ".join(parts) + "."


def _weight(robot: CalibratedRobot, file_format: str) -> str:
    if robot.identified.weight is None:
        return ("Weight: none. The model was identified without the arm's weight (its joint "
                "springs answer the external loads alone)" + (", so gravity is 0 here."
                                                               if file_format == "MJCF" else "."))
    text = f"Weight: gravity {robot.gravity_m_per_s2.tolist()} [m/s^2] in the base frame"
    if robot.tool is not None:
        text += (f"; the calibration tool's {robot.tool.mass_kg!r} kg at "
                 f"{list(robot.tool.position_mm)} [mm] in {robot.robot.tool_body}, replacing "
                 f"that body's mass and centre of mass (its rotational inertia kept)")
    if robot.mass_scale != 1.0:
        text += (f"; every link's mass and inertia and the tool's mass {robot.mass_scale!r} times "
                 f"the robot file's, the scale the identified k_mass (the weight's sag beyond the "
                 f"nominal masses) say")
    law = robot.compensator
    if law is not None:
        joint = robot.robot.joint_names[law.joint]
        text += (f"; the weight compensator on {joint}, a torsion spring applying "
                 f"{law.torque_at_reference_Nm!r} + {law.rate_Nm_per_rad!r} (q - "
                 f"{law.reference_rad!r}) [N*m] at joint value q")
        text += (" (the joint's stiffness and springref)" if file_format == "MJCF"
                 else " (URDF has no spring element: apply it as a joint torque)")
    return text + "."


def _tracker(robot: CalibratedRobot, file_format: str) -> str:
    if robot.tracker_in_base is None:
        return "Tracker: the model was identified in the base frame; no tracker placement."
    where = ("the body 'tracker' of the scene file beside this one" if file_format == "MJCF"
             else "the link 'tracker', fixed to the root link")
    matrix = np.array2string(robot.tracker_in_base, precision=17, separator=", ",
                             max_line_width=200).replace("\n", "")
    return (f"Tracker: {where}, the tracker frame at its identified placement in the base frame "
            f"(4x4, [mm]): {matrix}.")
