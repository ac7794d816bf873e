"""The calibrated robot: the robot's MuJoCo specification with every identified deviation applied.

What the writers (:mod:`~testbed.calibrated_model.mjcf_file`, :mod:`~testbed.calibrated_model.urdf_file`)
put into a file, decided once here from an identified model (never from the truth). Each kind of
parameter (:data:`~testbed.robot.parameter_names.KINDS`) goes into the model so that the file's
joint coordinate is the model's joint angle, the angle the identified model is evaluated at:

- ``length`` and ``rotation``, the placements of the links, the tool and the target sites: as
  both engines apply them (:func:`testbed.robot.perturbation.perturb_spec`): shifted positions, the
  bodies turned about their joints' anchors;
- ``offset``, the joints' zero offsets: baked into the link, its body turned by the offset about
  the joint's axis through its anchor (moved along a slide's axis), so that at joint value q the
  link stands where the identified model puts it at q (q + Δθ about the nominal link). A turn about
  the joint's own axis and anchor commutes with the joint's motion, whatever the joint's ``ref``,
  and a URDF has no ``ref``: both formats take the same geometry;
- ``compliance``, the joints' compliances k: the joint stiffness 1/k [N*m/rad] ([N/m]) as the
  gain kp of the joint's position actuator (the command is its ``ctrl``; the actuator holds
  ``kp (ctrl - q)``, the virtual-joint spring of Wu et al.); a joint whose compliance was not
  identified is rigid in the identified model (stiffness inf) and keeps the file's actuator;
- ``frame``, the base frame's placement in the tracker frame: no part of the robot; the writers
  place the tracker at the identified registration (:attr:`CalibratedRobot.tracker_in_base`);
- ``mass``, the weight's sag beyond the nominal masses (``k_mass`` = k (s - 1)): every body's
  mass and inertia and the calibration tool's mass s times the file's, s the one scale the joints
  agree on (:mod:`~testbed.calibrated_model.mass_scale`, which refuses joints that disagree).

The arm's weight, where the model has it (:class:`~testbed.estimator.arm_weight.ArmWeight`): the
gravity vector (base frame), the calibration tool's point mass replacing the tool body's mass and
centre of mass (its rotational inertia kept, which moves no static pose), and the weight
compensator as MuJoCo's own joint spring (``stiffness`` = -c, ``springref`` its neutral angle in the
file's joint coordinate: the compensator acts on the link's true angle, joint value plus offset).
A weightless model gets gravity 0: its compliances were identified under the external loads alone,
and the file's statics are the model's only so.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass

import mujoco
import numpy as np

from testbed.calibrated_model.mass_scale import identified_mass_scale, scale_body_masses
from testbed.errors import InputError
from testbed.estimator.identified_model import IdentifiedModel
from testbed.robot.compensator import WeightCompensator
from testbed.robot.parameter_names import KINDS
from testbed.robot.parameters import Deviation, ParameterSet
from testbed.robot.perturbation import perturb_spec
from testbed.robot.robot_model import RobotModel
from testbed.robot.tool_mass import ToolMass

# How each kind of parameter reaches the file (the module docstring says how); a kind missing here
# is refused by :func:`calibrated_robot` rather than dropped.
REPRESENTED_KINDS = ("length", "rotation", "offset", "frame", "compliance", "mass")
MM_PER_M = 1000.0


RIGID_WITHIN_STD = 3.0  # a compliance at most this many std below 0 is written rigid

@dataclass(frozen=True, eq=False)  # holds a MuJoCo specification and arrays
class CalibratedRobot:
    """The robot as identified, ready to be written.

    Attributes:
        identified: The identified model it comes from.
        spec: The robot's MuJoCo specification with the geometry, the offsets, the joint stiffness
            and the weight applied.
        moved_bodies: The bodies whose placement (``pos`` and ``quat``) the identification changed.
        moved_sites: The target sites it moved.
        stiffness_Nm_per_rad: Shape (n,), the identified joint stiffness 1/k, inf for a joint held
            rigid, in [N*m/rad] ([N/m] for a slide).
        added_actuators: The joints that got a position actuator of their own (the file had none).
        gravity_m_per_s2: Shape (3,), the gravity vector in the base frame, [m/s^2] (0: weightless).
        tool: The calibration tool's point mass in the tool frame, or None.
        compensator: The weight compensator on the file's joint coordinate (its reference angle
            lowered by the joint's offset), or None.
        tracker_in_base: The tracker frame in the base frame, shape (4, 4), lengths in [mm]
            (the inverse of the identified registration), or None for a base-frame model.
        held_rigid: Identified compliances not above 0 but within :data:`RIGID_WITHIN_STD` standard
            errors of it, written as rigid joints: one sentence each, with the estimate.
        mass_scale: The factor on every body's mass and the tool's that the identified ``k_mass``
            say (1 for a model without them).
        scaled_bodies: The bodies whose mass and inertia were scaled.
    """

    identified: IdentifiedModel
    spec: mujoco.MjSpec
    moved_bodies: tuple[str, ...]
    moved_sites: tuple[str, ...]
    stiffness_Nm_per_rad: np.ndarray
    added_actuators: tuple[str, ...]
    gravity_m_per_s2: np.ndarray
    tool: ToolMass | None
    compensator: WeightCompensator | None
    tracker_in_base: np.ndarray | None
    held_rigid: tuple[str, ...] = ()
    mass_scale: float = 1.0
    scaled_bodies: tuple[str, ...] = ()

    @property
    def robot(self) -> RobotModel:
        return self.identified.robot

    def compile(self) -> mujoco.MjModel:
        """The calibrated robot as MuJoCo compiles it."""
        return self.spec.compile()


def calibrated_robot(model: IdentifiedModel) -> CalibratedRobot:
    """The robot of an identified model with its identified values applied.

    Raises:
        InputError: a parameter kind no file can hold, or a model that does not state whether it
            carries the arm's weight.
    """
    kinds = {spec.kind for spec in model.parameters.specs}
    unknown = sorted(kinds - set(REPRESENTED_KINDS), key=KINDS.index)
    if unknown:
        raise InputError(f"the identified model holds parameters of kind {', '.join(unknown)}, "
                         f"which the exported model cannot represent; export a model identified "
                         f"without them")
    if not model.weight_stated:
        raise InputError(
            f"the identified model of scenario '{model.scenario}' does not state whether its joint "
            f"springs held the arm's weight, so the file would drop or invent the weight: identify "
            f"again (python -m testbed identify) to write an identified.csv that records it")
    robot = model.robot
    spec = robot.spec()
    geometric = _of_kinds(model, ("length", "rotation"))
    moved_bodies: list[str] = []
    moved_sites: list[str] = []
    if geometric is not None:
        perturb_spec(spec, geometric, robot)
        moved_bodies, moved_sites = _moved(geometric, robot)
    offsets = np.zeros(robot.n_joints)
    offset = _of_kinds(model, ("offset",))
    if offset is not None:
        offsets = offset.joint_offsets()
        _bake_offsets(spec, offsets, robot)
        moved_bodies += [robot.body_names[j] for j in np.flatnonzero(offsets)]
    stiffness, added, held_rigid = _apply_stiffness(spec, model, robot)
    scale = identified_mass_scale(model)
    scaled = scale_body_masses(spec, scale, robot.tool_body) if scale != 1.0 else ()
    gravity, tool, compensator = _apply_weight(spec, model, robot, offsets, scale)
    registration = model.registration
    tracker = None if registration is None else np.linalg.inv(registration.transform)
    order = {name: i for i, name in enumerate((*robot.body_names, robot.tool_body))}
    return CalibratedRobot(model, spec, tuple(sorted(set(moved_bodies), key=order.__getitem__)),
                           tuple(moved_sites), stiffness, added, gravity, tool, compensator,
                           tracker, held_rigid, scale, scaled)


def _of_kinds(model: IdentifiedModel, kinds: tuple[str, ...]) -> Deviation | None:
    """The identified values of some kinds of parameter as one deviation, or None for none."""
    keep = np.isin([spec.kind for spec in model.parameters.specs], kinds)
    if not keep.any():
        return None
    specs = tuple(spec for spec, k in zip(model.parameters.specs, keep, strict=True) if k)
    return Deviation(ParameterSet(specs, model.parameters.space), model.estimate[keep])


def _moved(deviation: Deviation, robot: RobotModel) -> tuple[list[str], list[str]]:
    """The bodies and target sites a deviation of placements moves (in perturb_spec's order)."""
    shifts = deviation.placement_shifts_mm()
    turns = deviation.placement_rotations_rad()
    placed = [*robot.body_names] + ([robot.tool_body] if robot.tool_parent_body else [])
    bodies = [name for i, name in enumerate(placed)
              if np.any(shifts[i]) or (i < robot.n_joints and np.any(turns[i]))]
    sites = [target for t, target in enumerate(robot.targets)
             if np.any(shifts[robot.n_joints + 1 + t])]
    return bodies, sites


def _bake_offsets(spec: mujoco.MjSpec, offsets: np.ndarray, robot: RobotModel) -> None:
    """Turn each link by its joint's zero offset about the joint's axis through its anchor (slide
    it along a slide's axis), so that joint value q puts it where q + offset put it before."""
    compiled = spec.compile()  # the placements as they stand after the geometric deviation
    for j, name in enumerate(robot.body_names):
        if not offsets[j]:
            continue
        body, axis = spec.body(name), compiled.jnt_axis[j].copy()
        quat = compiled.body(name).quat.copy()
        if robot.prismatic[j]:
            moved = np.empty(3)
            mujoco.mju_rotVecQuat(moved, axis * offsets[j], quat)
            body.pos = np.asarray(body.pos) + moved
            continue
        turn = np.empty(4)
        mujoco.mju_axisAngle2Quat(turn, axis, float(offsets[j]))
        anchor = compiled.jnt_pos[j].copy()
        turned, kept = np.empty(3), np.empty(3)
        mujoco.mju_rotVecQuat(turned, anchor, turn)
        mujoco.mju_rotVecQuat(kept, anchor - turned, quat)  # the anchor stays where it was
        product = np.empty(4)
        mujoco.mju_mulQuat(product, quat, turn)
        body.alt.type = mujoco.mjtOrientation.mjORIENTATION_QUAT
        body.quat = product
        body.pos = np.asarray(body.pos) + kept


def _apply_stiffness(spec: mujoco.MjSpec, model: IdentifiedModel, robot: RobotModel):
    """Set kp = 1/k on each identified joint's position actuator (adding one where the file has
    none); returns the stiffness per joint (inf: rigid), the joints given an actuator and the
    compliances held rigid.

    A compliance estimated at or below 0 has no stiffness 1/k (a negative one pushes the joint away
    from its command: no simulator holds it). Within :data:`RIGID_WITHIN_STD` standard errors of 0,
    the data cannot tell it from a stiff joint, and the joint is written rigid, said so; farther,
    the estimate says the model is wrong, and it is refused."""
    stiffness = np.full(robot.n_joints, np.inf)
    added, held_rigid = [], []
    for spec_, value, std in zip(model.parameters.specs, model.estimate, model.std, strict=True):
        if spec_.kind != "compliance":
            continue
        if not value > 0:
            if not value >= -RIGID_WITHIN_STD * std:
                raise InputError(
                    f"the identified compliance {spec_.name} = {value:.4g} ± {std:.2g} rad/(N*m) "
                    f"is negative by more than {RIGID_WITHIN_STD:g} standard errors: no joint "
                    f"stiffness 1/k holds it and the data say the model does not describe this "
                    f"joint; identify again without {spec_.name} (a joint that does not yield is "
                    f"rigid), or with more loaded poses that turn it")
            held_rigid.append(f"{spec_.name} = {value:.4g} ± {std:.2g} rad/(N*m), not above 0 "
                              f"but within {RIGID_WITHIN_STD:g} standard errors of it, is held "
                              f"rigid (the identified model's positions under load differ by its "
                              f"share)")
            continue
        j = spec_.index
        stiffness[j] = 1.0 / value
        joint = robot.joint_names[j]
        if robot.servo_actuators[j] < 0:
            servo = spec.add_actuator(name=f"calibrated_spring_{joint}", target=joint,
                                      trntype=mujoco.mjtTrn.mjTRN_JOINT)
            servo.set_to_position(kp=stiffness[j])
            added.append(joint)
            continue
        actuator = spec.actuators[int(robot.servo_actuators[j])]
        gain, bias = np.array(actuator.gainprm), np.array(actuator.biasprm)
        gain[0], bias[1] = stiffness[j], -stiffness[j]
        actuator.gainprm, actuator.biasprm = gain, bias
    return stiffness, tuple(added), tuple(held_rigid)


def _apply_weight(spec: mujoco.MjSpec, model: IdentifiedModel, robot: RobotModel,
                  offsets: np.ndarray, mass_scale: float = 1.0):
    """Gravity, the tool's mass (times ``mass_scale``) and the compensator's spring of the
    model's weight."""
    weight = model.weight
    if weight is None:
        spec.option.gravity = np.zeros(3)
        return np.zeros(3), None, None
    gravity = np.array(weight.gravity.gravity_m_per_s2, dtype=float)
    spec.option.gravity = gravity
    tool = weight.gravity.tool
    if tool is not None:
        tool = dataclasses.replace(tool, mass_kg=mass_scale * tool.mass_kg)
        body = spec.body(robot.tool_body)
        body.explicitinertial = True
        body.mass = tool.mass_kg
        body.ipos = np.asarray(tool.position_mm) / MM_PER_M
    compensator = weight.compensator
    if compensator is not None:
        j = compensator.joint
        compensator = dataclasses.replace(compensator,
                                          reference_rad=float(compensator.reference_rad - offsets[j]))
        joint = spec.joint(robot.joint_names[j])
        joint.stiffness = [-compensator.rate_Nm_per_rad, 0.0, 0.0]
        degrees = np.rad2deg(1.0) if spec.compiler.degree else 1.0  # a hinge's unit in the file
        joint.springref = compensator.neutral_rad * degrees + joint.ref
    return gravity, tool, compensator
