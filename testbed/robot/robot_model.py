"""The robot description shared by the simulated truth (MuJoCo) and the estimator (pinocchio).

Both engines load the same MJCF file; nothing here copies its geometry. What this module adds is
what the rest of the testbed relies on, read from the file by :mod:`testbed.robot.model_file`: the
joint chain, its limits, the map from the controller's joint angles to the model's, the stiffness
and the weight compensator the file states, the tool and its SMR site, the parameter space, and
input checks. Any serial arm in menagerie's conventions loads; a file that does not describe one is
refused when it is loaded, before any work.
"""

from __future__ import annotations

import functools
from dataclasses import dataclass
from pathlib import Path

import mujoco
import numpy as np

from testbed.errors import JointLimitError, ModelFileError, ParameterError
from testbed.robot import model_file
from testbed.robot.compensator import WeightCompensator
from testbed.robot.controller_angles import ROUND_TRIP_TOLERANCE, ControllerAngles
from testbed.robot.model_file import FLANGE_SITE, SMR_SITE, compile_mjcf
from testbed.robot.parameter_space import ParameterSet, ParameterSpace
from testbed.robot.pinocchio_model import check_engines_agree, read_pinocchio

__all__ = ["ASSETS_DIR", "FLANGE_SITE", "KR270_MJCF", "KR270_SCENE", "SMR_SITE", "RobotModel",
           "compile_mjcf", "load_robot"]

ASSETS_DIR = Path(__file__).resolve().parents[2] / "assets"
KR270_MJCF = ASSETS_DIR / "kuka_kr270" / "kr270.xml"


def model_label(path: str | Path) -> str:
    """How files name a model: ``assets/…`` for a robot shipped here (so a committed result reads the
    same on every machine), else the absolute path."""
    path = Path(path).resolve()
    return (str(path.relative_to(ASSETS_DIR.parent)) if path.is_relative_to(ASSETS_DIR)
            else str(path))
KR270_SCENE = ASSETS_DIR / "kuka_kr270" / "scene.xml"
# Poses rounded to the controller's steps stay this far inside the limits, in [rad] ([m]): the
# round-off of a plan file's trip (to the controller's degrees and back) is far below it.
LIMIT_MARGIN_RAD = 1e-9
_WORLD_BODY = "world"


@dataclass(frozen=True, eq=False)  # holds arrays; one object per file (load_robot caches)
class RobotModel:
    """A serial robot as described by one MJCF file.

    Joint values are in [rad] for hinges and [m] for slides (MuJoCo's and pinocchio's ``q``);
    the ``_rad`` names below say so for the hinges that every arm has.

    Attributes:
        mjcf_path: The robot file (the robot alone, no scene).
        joint_names: The n joints, in chain order (the file's body order).
        body_names: The body of each joint.
        parent_body_names: The parent body of each joint's body (``"world"`` for a top body); a
            placement's translation parameters shift along this body's axes.
        prismatic: Shape (n,), whether each joint slides.
        lower_rad: Lower joint limits, shape (n,), in [rad] ([m] for a slide).
        upper_rad: Upper joint limits, shape (n,), in [rad] ([m] for a slide).
        controller: How the controller's joint angles map to these (q_model = C q_controller +
            o) and the controller's own range, as the file states them
            (:func:`testbed.robot.model_file.controller_angles`); None when the file states none:
            the controller shows the model's angles.
        controller_resolution_deg: The smallest step of each of the controller's joint angles,
            shape (n,), in [deg] ([mm] for a slide), the plan columns' units: a plan's angles are
            multiples of it (the file's ``testbed:controller_resolution_deg``, 0.001 where it
            states none; :func:`testbed.robot.model_file.controller_resolution`).
        stiffness_Nm_per_rad: Joint stiffness as the file states it, shape (n,), in [N*m/rad]
            ([N/m] for a slide), inf for a rigid joint; None when the file states none
            (:func:`testbed.robot.model_file.joint_stiffness`): geometric work runs, work that
            needs the compliances is refused (:meth:`require_stiffness`).
        servo_actuators: Shape (n,), the position actuator of each joint, -1 for none.
        servo_kp: Shape (n,), each position actuator's gain kp, inf for none, in [N*m/rad]
            ([N/m]): the joint stiffness only where the file says so.
        compensator: The weight compensator the file states (its ``testbed:compensator``), or
            None.
        shift_rotations: Shape (n+1, 3, 3): the frame of each placement's translation parameters
            (the parent body's) in the frame of the joint before it, the tool's last (see
            :func:`testbed.robot.model_file.shift_rotations`); the identity in most files.
        tool_body: The body carrying the ``smr`` site (the last link or a body fixed to it).
        targets: The tool's target sites, the points a measurement row can name in its
            ``target`` column: ``smr`` first, then every site ``smr_<name>`` on the tool body
            (:func:`testbed.robot.model_file.target_sites`; docs/robot.md, "Several targets").
        tool_parent_body: The tool body's parent, or ``""`` when the tool is the last link.
        flange_site: ``"attachment_site"`` if the file has it, else ``""``.
        keyframes: The file's named keyframes (``home``, ``test``), joint values in [rad] or [m].
        reach_mm: The SMR's largest distance from the first joint's anchor, an upper bound in
            [mm] (see :func:`testbed.robot.model_file.reach_mm`).
        rated_force_N: The rated payload's weight (the file's ``testbed:rated_force_N``), in [N];
            None when the file does not give it.
        joint_speed_rad_s: Each controller axis's speed limit (the file's
            ``testbed:joint_speed_deg_s``), shape (n,), in [rad/s] ([m/s] for a slide); None when
            the file does not give them.
        maker: Who makes the arm (the file's ``testbed:maker``), "" when not stated.
        robot_language: The language its controller is programmed in (the file's
            ``testbed:robot_language``: ``KRL``, ``TP``, …), "" when not stated.
        parameters: Every parameter of the robot, with the file's own names.
    """

    mjcf_path: Path
    joint_names: tuple[str, ...]
    body_names: tuple[str, ...]
    parent_body_names: tuple[str, ...]
    prismatic: np.ndarray
    lower_rad: np.ndarray
    upper_rad: np.ndarray
    controller: ControllerAngles | None
    controller_resolution_deg: np.ndarray
    stiffness_Nm_per_rad: np.ndarray | None
    servo_actuators: np.ndarray
    servo_kp: np.ndarray
    compensator: WeightCompensator | None
    shift_rotations: np.ndarray
    tool_body: str
    targets: tuple[str, ...]
    tool_parent_body: str
    flange_site: str
    keyframes: dict
    reach_mm: float
    rated_force_N: float | None
    joint_speed_rad_s: np.ndarray | None
    maker: str
    robot_language: str
    parameters: ParameterSpace

    @property
    def n_joints(self) -> int:
        return len(self.joint_names)

    @property
    def stiffness_stated(self) -> bool:
        """Whether the file states its joint stiffness."""
        return self.stiffness_Nm_per_rad is not None

    @property
    def compliance_rad_per_Nm(self) -> np.ndarray:
        """Joint compliances k = 1/stiffness, shape (n,), in [rad/(N*m)] ([m/N]); 0 is rigid.

        Raises:
            ModelFileError: the file states no stiffness (:meth:`require_stiffness`).
        """
        self.require_stiffness("reading the joint compliances")
        return 1.0 / self.stiffness_Nm_per_rad

    def require_stiffness(self, needed_by: str) -> None:
        """Refuse work that needs the joint stiffness on a file that does not state it.

        Args:
            needed_by: What needs it, for the message (``"scenario 'combined': its truth
                deflects under loads"``).

        Raises:
            ModelFileError: naming the file, its actuators' kp and the XML line to add.
        """
        if not self.stiffness_stated:
            fix = model_file.stiffness_fix(self.mjcf_path, self.joint_names, self.servo_kp)
            raise ModelFileError(f"{needed_by} needs the joint stiffness, but {fix}")

    @property
    def joint_columns(self) -> tuple[str, ...]:
        """Table columns of the commanded joint values, as the controller shows them: ``q1_deg …``,
        ``q3_mm`` for a slide."""
        return tuple(f"q{j + 1}_{'mm' if slide else 'deg'}" for j, slide in enumerate(self.prismatic))

    @property
    def test_q_rad(self) -> np.ndarray | None:
        """The file's ``test`` keyframe, shape (n,), or None."""
        return self.keyframes.get("test")

    def parameter_set(self, selection) -> ParameterSet:
        """A set of this robot's parameters (named set, ``+``-union or list of names)."""
        return self.parameters.parameter_set(selection)

    def spec(self) -> mujoco.MjSpec:
        """A fresh, editable MuJoCo specification of the robot."""
        return mujoco.MjSpec.from_file(str(self.mjcf_path))

    def pinocchio_model(self):
        """The estimator's nominal model: pinocchio's reading of the same MJCF file."""
        return _pinocchio_model(self.mjcf_path)

    def to_table_units(self, q: np.ndarray) -> np.ndarray:
        """Joint values (..., n) in the tables' units: [deg] for hinges (``np.rad2deg`` exactly),
        [mm] for slides."""
        return np.asarray(q, dtype=float) * np.where(self.prismatic, 1000.0, 180.0 / np.pi)

    def from_table_units(self, values: np.ndarray) -> np.ndarray:
        """Joint values (..., n) from [deg] and [mm] to [rad] (``np.deg2rad`` exactly) and [m]."""
        return np.asarray(values, dtype=float) * np.where(self.prismatic, 0.001, np.pi / 180.0)

    def to_controller(self, q_rad: np.ndarray) -> np.ndarray:
        """The controller's joint values (..., n) of model values (..., n), in [rad] ([m]);
        ``q_rad`` itself when the file states no map."""
        return q_rad if self.controller is None else self.controller.to_controller(q_rad)

    def from_controller(self, q_rad: np.ndarray) -> np.ndarray:
        """The model's joint values (..., n) of the controller's (..., n), in [rad] ([m]);
        ``q_rad`` itself when the file states no map."""
        return q_rad if self.controller is None else self.controller.to_model(q_rad)

    def round_to_controller(self, q_rad: np.ndarray) -> np.ndarray:
        """The model configurations (..., n) a controller takes for ``q_rad`` (..., n): each of the
        controller's angles rounded to its resolution (``controller_resolution_deg``), in [rad]
        ([m]). Where the nearest step lies outside a limit (the model's box or the controller's
        range), or within :data:`LIMIT_MARGIN_RAD` of it, the joint takes the step inside, so that
        the pose survives its trip through a plan file; the result rounds to itself.
        """
        q = np.asarray(q_rad, dtype=float)
        step = self.controller_resolution_deg
        k = np.rint(self.to_table_units(self.to_controller(q)) / step)
        inward = np.sign(np.diag(np.eye(self.n_joints) if self.controller is None
                                 else self.controller.coupling))  # model joint j follows k_j
        for _ in range(2):  # a coupled joint (FANUC's θ3 = J3 + J2) may need a second pass
            q_c = self.from_table_units(k * step)
            rounded = self.from_controller(q_c)
            low = rounded < self.lower_rad + LIMIT_MARGIN_RAD
            high = rounded > self.upper_rad - LIMIT_MARGIN_RAD
            k = k + inward * (low.astype(float) - high)
            if self.controller is not None and self.controller.has_range:
                k = k + (q_c < self.controller.lower + LIMIT_MARGIN_RAD) - (
                    q_c > self.controller.upper - LIMIT_MARGIN_RAD).astype(float)
        return self.from_controller(self.from_table_units(k * step))

    def within_controller_range(self, q_rad: np.ndarray) -> np.ndarray:
        """Whether each model configuration (..., n) is inside the controller's range, shape
        (...); all True when the file states none."""
        q = np.asarray(q_rad, dtype=float)
        if self.controller is None or not self.controller.has_range:
            return np.ones(q.shape[:-1], dtype=bool)
        return np.all(self.controller.excess(q) <= ROUND_TRIP_TOLERANCE, axis=-1)

    def check_configurations(self, q_rad: np.ndarray) -> np.ndarray:
        """Return ``q_rad`` as an array of shape (..., n) after checking it against the limits:
        the model's box, then the controller's range (where the file states one).

        Raises:
            JointLimitError: naming the first offending configuration, the joint and by how much
                (a controller limit in the controller's angle, the plan column's).
        """
        q = np.asarray(q_rad, dtype=float)
        n = self.n_joints
        if q.shape[-1:] != (n,):
            raise JointLimitError(
                f"configurations must have {n} joint values in their last axis, got shape {q.shape}"
            )
        if not np.all(np.isfinite(q)):
            raise JointLimitError("configurations contain NaN or infinite joint angles")
        excess = np.maximum(self.lower_rad - q, q - self.upper_rad)
        if np.any(excess > 0):
            flat = excess.reshape(-1, n)
            row, joint = np.unravel_index(np.argmax(flat), flat.shape)
            unit = "mm" if self.prismatic[joint] else "deg"
            scale = self.to_table_units(np.ones(n))[joint]
            value, lo, hi, by = (scale * x for x in (
                q.reshape(-1, n)[row, joint], self.lower_rad[joint], self.upper_rad[joint],
                flat[row, joint]))
            model = ("" if self.controller is None else
                     " (the model's angle, from the controller's by the file's coupling)")
            raise JointLimitError(
                f"configuration {row}: joint {self.joint_names[joint]} = {value:.4f} {unit}{model} "
                f"is outside its range [{lo:g}, {hi:g}] {unit} by {by:.4f} {unit}; move it inside "
                f"the range"
            )
        outside = self.controller_range_violation(q.reshape(-1, n))
        if outside is not None:
            raise JointLimitError(f"configuration {outside[0]}: {outside[1]}; move it inside the "
                                  f"range")
        return q

    def controller_range_violation(self, q_rad: np.ndarray) -> tuple[int, str] | None:
        """The first of the configurations (m, n) outside the controller's range and what is wrong
        with it, in the controller's terms (the plan column's); None when all are inside."""
        outside = ~self.within_controller_range(q_rad)
        if not outside.any():
            return None
        row = int(np.argmax(outside))
        excess = self.controller.excess(q_rad[row])
        joint = int(np.argmax(excess))
        scale = self.to_table_units(np.ones(self.n_joints))[joint]
        value = scale * self.controller.to_controller(q_rad[row])[joint]
        lo, hi, by = (scale * x for x in (self.controller.lower[joint],
                                          self.controller.upper[joint], excess[joint]))
        unit = "mm" if self.prismatic[joint] else "deg"
        return row, (f"joint {self.joint_names[joint]} reads {value:.4f} {unit} on the controller "
                     f"({self.joint_columns[joint]}), outside the controller's range [{lo:g}, "
                     f"{hi:g}] {unit} by {by:.4f} {unit} ({self.mjcf_path.name}, "
                     f"testbed:controller_range_deg)")

    def random_configurations(self, rng: np.random.Generator, n: int) -> np.ndarray:
        """``n`` configurations drawn uniformly within the joint limits, shape (n, n_joints): in the
        model's box, and by rejection inside the controller's range where the file states one."""
        q = rng.uniform(self.lower_rad, self.upper_rad, size=(n, self.n_joints))
        if self.controller is None or not self.controller.has_range:
            return q
        kept = [q[self.within_controller_range(q)]]
        for _ in range(1000):
            if sum(len(k) for k in kept) >= n:
                return np.concatenate(kept)[:n]
            q = rng.uniform(self.lower_rad, self.upper_rad, size=(max(n, 64), self.n_joints))
            kept.append(q[self.within_controller_range(q)])
        raise ModelFileError(
            f"{self.mjcf_path}: almost no configuration in the joints' box lies inside the "
            f"controller's range (testbed:controller_range_deg); check that the range is stated "
            f"in the controller's angles, and the coupling")


def load_robot(mjcf_path: str | Path | None = None) -> RobotModel:
    """Load a robot description, by default the KR 270 of ``assets/kuka_kr270``.

    Raises:
        ModelFileError: the file is missing, MuJoCo or pinocchio cannot read it, or it does not
            describe a serial arm with an ``smr`` site (:mod:`testbed.robot.model_file` says which).
    """
    return _load_robot(Path(mjcf_path).resolve() if mjcf_path is not None else KR270_MJCF)


@functools.lru_cache(maxsize=8)
def _load_robot(path: Path) -> RobotModel:
    model = compile_mjcf(path)
    chain = model_file.joint_chain(model, path)
    lower, upper = model_file.joint_limits(model, chain, path)
    check_engines_agree(model, _pinocchio_model(path), chain, lower, upper, path)
    names = functools.partial(mujoco.mj_id2name, model, mujoco.mjtObj.mjOBJ_BODY)
    last_link = int(chain.bodies[-1])
    has_tool = chain.tool_body != last_link
    aliases, alias_sets = model_file.parameter_names(model, path)
    servos, kp, stiffness = model_file.joint_stiffness(model, chain, path)
    compensator = model_file.compensator_constants(model, chain, path)
    controller = model_file.controller_angles(model, chain, path)
    targets = model_file.target_sites(model, chain, path)
    scale_of_table_units = np.where(chain.prismatic, 0.001, np.pi / 180.0)  # from_table_units'
    if controller is not None:
        controller = ControllerAngles.from_table_units(*controller, scale_of_table_units)
    speeds = model_file.joint_speeds(model, chain, path)
    maker, language = model_file.controller_identity(model)
    try:
        space = ParameterSpace.build(path, model.jnt_axis[chain.joints], chain.prismatic, has_tool,
                                     aliases, alias_sets, targets)
    except ParameterError as exc:
        raise ModelFileError(f"{path}: in the file's parameter names, {exc}") from None
    return RobotModel(
        mjcf_path=path,
        joint_names=tuple(mujoco.mj_id2name(model, mujoco.mjtObj.mjOBJ_JOINT, int(j))
                          for j in chain.joints),
        body_names=tuple(names(int(b)) for b in chain.bodies),
        parent_body_names=tuple(names(int(model.body_parentid[b])) for b in chain.bodies),
        prismatic=chain.prismatic,
        lower_rad=lower,
        upper_rad=upper,
        controller=controller,
        controller_resolution_deg=model_file.controller_resolution(model, chain, path),
        stiffness_Nm_per_rad=stiffness,
        servo_actuators=servos,
        servo_kp=kp,
        compensator=None if compensator is None else WeightCompensator(*compensator),
        shift_rotations=model_file.shift_rotations(model, chain),
        tool_body=names(chain.tool_body),
        targets=targets,
        tool_parent_body=names(int(model.body_parentid[chain.tool_body])) if has_tool else "",
        flange_site=FLANGE_SITE if mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_SITE,
                                                     FLANGE_SITE) >= 0 else "",
        keyframes=model_file.keyframes(model),
        reach_mm=model_file.reach_mm(model, chain, lower, upper),
        rated_force_N=model_file.rated_force_N(model, path),
        joint_speed_rad_s=None if speeds is None else speeds * scale_of_table_units,
        maker=maker,
        robot_language=language,
        parameters=space,
    )


@functools.lru_cache(maxsize=8)
def _pinocchio_model(path: Path):
    return read_pinocchio(path)
