"""The calibrated robot as a URDF file, for ROS and pinocchio.

Written from MuJoCo's compilation of the calibrated specification
(:mod:`~testbed.calibrated_model.calibrated_robot`) at joint values 0, with every digit. A URDF
joint turns its child link about an axis through the link's origin, so each link's frame is its
MuJoCo body's frame moved to the joint's anchor (same axes); its geoms and inertial are expressed
in that frame. The MuJoCo world body is the root link ``world``, the robot's base frame; every site
(the targets ``smr``…, ``attachment_site``) is a massless link fixed to its body, so that
``tf`` and pinocchio have a frame of that name; a model identified in the tracker's frame gets a
link ``tracker`` fixed to ``world`` at the tracker's identified placement.

What a URDF has no element for is stated in comments where a ROS user reads the joint: the
identified joint stiffness (the header, and a ``testbed:stiffness_Nm_per_rad`` comment in each
``<joint>``), the gravity vector and the weight compensator (the header). A ``<mujoco>`` element
tells MuJoCo's URDF reader to keep the fixed links and the visuals, so MuJoCo loads the file too.

Geoms: boxes, spheres and cylinders as they are, a capsule as a cylinder and two spheres; geoms that
collide (contype or conaffinity set) are ``<collision>``, the others ``<visual>``. Ellipsoids,
meshes, planes and height fields have no URDF shape the testbed writes: refused, naming the geom.
"""

from __future__ import annotations

from pathlib import Path
from xml.sax.saxutils import quoteattr

import mujoco
import numpy as np

from testbed.atomic import write_text
from testbed.calibrated_model.calibrated_robot import MM_PER_M, CalibratedRobot
from testbed.calibrated_model.provenance import provenance_lines
from testbed.errors import InputError

WORLD_LINK = "world"
TRACKER_LINK = "tracker"
_GIMBAL_LOCK = 1e-10  # |cos pitch| below this: the roll and yaw of one turn, yaw set to 0


def write_urdf(robot: CalibratedRobot, out: Path) -> None:
    """Write the calibrated robot to ``out`` as URDF, atomically.

    Raises:
        InputError: a geom of a shape URDF cannot hold (the message names it and the fix).
    """
    write_text(out, urdf_text(robot))


def urdf_text(robot: CalibratedRobot) -> str:
    """The URDF text of the calibrated robot."""
    model = robot.compile()
    data = mujoco.MjData(model)
    data.qpos[:] = 0.0  # the URDF's zero (MjData starts at qpos0, the joints' ref)
    mujoco.mj_kinematics(model, data)
    frames = _link_frames(model, data)
    name = mujoco.mj_id2name
    lines = ['<?xml version="1.0"?>', "<!--"]
    lines += [f"  {line}" for line in provenance_lines(robot, "URDF")]
    lines += ["-->", f'<robot name={quoteattr(_robot_name(robot))}>',
              '  <mujoco><compiler fusestatic="false" discardvisual="false" strippath="false"/>'
              '</mujoco>']
    lines += _materials(model)
    speeds = robot.robot.joint_speed_rad_s
    for body in range(model.nbody):
        lines += _link(model, data, body, frames[body])
        if body == 0:
            continue
        parent = int(model.body_parentid[body])
        origin = np.linalg.inv(frames[parent]) @ frames[body]
        lines += _joint(model, robot, body, parent, origin, speeds)
    for site in range(model.nsite):
        body = int(model.site_bodyid[site])
        origin = np.linalg.inv(frames[body]) @ _pose(data.site_xpos[site], data.site_xmat[site])
        site_name = name(model, mujoco.mjtObj.mjOBJ_SITE, site)
        lines += [f"  <link name={quoteattr(site_name)}/>",
                  *_fixed(f"{site_name}_site", _link_name(model, body), site_name, origin)]
    if robot.tracker_in_base is not None:
        tracker = robot.tracker_in_base.copy()
        tracker[:3, 3] /= MM_PER_M
        lines += [f"  <link name={quoteattr(TRACKER_LINK)}/>",
                  *_fixed(f"{TRACKER_LINK}_placement", WORLD_LINK, TRACKER_LINK, tracker)]
    lines.append("</robot>")
    return "\n".join(lines) + "\n"


def _robot_name(robot: CalibratedRobot) -> str:
    return f"{robot.robot.mjcf_path.stem}_calibrated"


def _link_name(model: mujoco.MjModel, body: int) -> str:
    return WORLD_LINK if body == 0 else mujoco.mj_id2name(model, mujoco.mjtObj.mjOBJ_BODY, body)


def _pose(position, matrix) -> np.ndarray:
    out = np.eye(4)
    out[:3, :3] = np.asarray(matrix, dtype=float).reshape(3, 3)
    out[:3, 3] = position
    return out


def _link_frames(model: mujoco.MjModel, data: mujoco.MjData) -> list[np.ndarray]:
    """Each body's link frame in the world at joint values 0: its axes, at its joint's anchor."""
    frames = []
    for body in range(model.nbody):
        if model.body_jntnum[body] > 1:
            raise InputError(f"body '{_link_name(model, body)}' has several joints; a URDF link "
                             f"has one")
        origin = data.xpos[body]
        if model.body_jntnum[body] == 1:
            origin = data.xanchor[int(model.body_jntadr[body])]
        frames.append(_pose(origin, data.xmat[body]))
    return frames


def _rpy(rotation: np.ndarray) -> tuple[float, float, float]:
    """URDF's roll, pitch, yaw of R = Rz(yaw) Ry(pitch) Rx(roll), accurate near pitch ±90°."""
    cos_pitch = float(np.hypot(rotation[0, 0], rotation[1, 0]))
    pitch = float(np.arctan2(-rotation[2, 0], cos_pitch))
    if cos_pitch < _GIMBAL_LOCK:
        return float(np.arctan2(-rotation[1, 2], rotation[1, 1])), pitch, 0.0
    return (float(np.arctan2(rotation[2, 1], rotation[2, 2])), pitch,
            float(np.arctan2(rotation[1, 0], rotation[0, 0])))


def _numbers(values) -> str:
    return " ".join(repr(float(x)) for x in np.ravel(values))


def _origin(pose: np.ndarray) -> str:
    return f'<origin xyz="{_numbers(pose[:3, 3])}" rpy="{_numbers(_rpy(pose[:3, :3]))}"/>'


def _fixed(joint: str, parent: str, child: str, origin: np.ndarray) -> list[str]:
    return [f'  <joint name={quoteattr(joint)} type="fixed">', f"    {_origin(origin)}",
            f"    <parent link={quoteattr(parent)}/>", f"    <child link={quoteattr(child)}/>",
            "  </joint>"]


def _materials(model: mujoco.MjModel) -> list[str]:
    """One URDF material per MuJoCo material the geoms use (and per geom of its own colour)."""
    out = {}
    for geom in range(model.ngeom):
        rgba = " ".join(f"{x:.6g}" for x in _rgba(model, geom))  # colours are float32
        out.setdefault(_material_name(model, geom),
                       f"  <material name={quoteattr(_material_name(model, geom))}><color "
                       f'rgba="{rgba}"/></material>')
    return list(out.values())


def _material_name(model: mujoco.MjModel, geom: int) -> str:
    material = int(model.geom_matid[geom])
    if material >= 0:
        return mujoco.mj_id2name(model, mujoco.mjtObj.mjOBJ_MATERIAL, material) or f"material{material}"
    return f"{_geom_name(model, geom)}_color"


def _geom_name(model: mujoco.MjModel, geom: int) -> str:
    return mujoco.mj_id2name(model, mujoco.mjtObj.mjOBJ_GEOM, geom) or f"geom{geom}"


def _rgba(model: mujoco.MjModel, geom: int) -> np.ndarray:
    material = int(model.geom_matid[geom])
    return model.mat_rgba[material] if material >= 0 else model.geom_rgba[geom]


def _link(model: mujoco.MjModel, data: mujoco.MjData, body: int, frame: np.ndarray) -> list[str]:
    """A body's link: its inertial and geoms in the link frame."""
    lines = [f"  <link name={quoteattr(_link_name(model, body))}>"]
    to_link = np.linalg.inv(frame)
    mass = float(model.body_mass[body])
    if body and mass > 0:
        inertial = to_link @ _pose(data.xipos[body], data.ximat[body])
        ixx, iyy, izz = (repr(float(x)) for x in model.body_inertia[body])
        lines += ["    <inertial>", f"      {_origin(inertial)}", f'      <mass value="{mass!r}"/>',
                  f'      <inertia ixx="{ixx}" ixy="0" ixz="0" iyy="{iyy}" iyz="0" izz="{izz}"/>',
                  "    </inertial>"]
    for geom in np.flatnonzero(model.geom_bodyid == body):
        pose = to_link @ _pose(data.geom_xpos[geom], data.geom_xmat[geom])
        lines += _geom(model, int(geom), pose)
    lines.append("  </link>")
    return lines


def _geom(model: mujoco.MjModel, geom: int, pose: np.ndarray) -> list[str]:
    """A geom as URDF ``<visual>`` or ``<collision>`` elements (a capsule as three)."""
    kind, size = int(model.geom_type[geom]), model.geom_size[geom]
    element = "collision" if model.geom_contype[geom] or model.geom_conaffinity[geom] else "visual"
    shapes: list[tuple[np.ndarray, str]] = []
    if kind == mujoco.mjtGeom.mjGEOM_BOX:
        shapes.append((pose, f'<box size="{_numbers(2 * size)}"/>'))
    elif kind == mujoco.mjtGeom.mjGEOM_SPHERE:
        shapes.append((pose, f'<sphere radius="{float(size[0])!r}"/>'))
    elif kind in (mujoco.mjtGeom.mjGEOM_CYLINDER, mujoco.mjtGeom.mjGEOM_CAPSULE):
        shapes.append((pose, f'<cylinder radius="{float(size[0])!r}" length="{float(2 * size[1])!r}"/>'))
        if kind == mujoco.mjtGeom.mjGEOM_CAPSULE:
            for end in (-1.0, 1.0):
                cap = pose.copy()
                cap[:3, 3] = pose[:3, 3] + end * size[1] * pose[:3, 2]
                shapes.append((cap, f'<sphere radius="{float(size[0])!r}"/>'))
    else:
        raise InputError(
            f"geom '{_geom_name(model, geom)}' is a {mujoco.mjtGeom(kind).name[7:].lower()}, which "
            f"the URDF export does not write (boxes, spheres, cylinders and capsules only); export "
            f"the calibrated model as MJCF (--format mjcf), or give the geom one of those shapes")
    lines = []
    for placement, shape in shapes:
        lines += [f"    <{element}>", f"      {_origin(placement)}",
                  f"      <geometry>{shape}</geometry>"]
        if element == "visual":
            lines.append(f"      <material name={quoteattr(_material_name(model, geom))}/>")
        lines.append(f"    </{element}>")
    return lines


def _joint(model: mujoco.MjModel, robot: CalibratedRobot, body: int, parent: int,
           origin: np.ndarray, speeds) -> list[str]:
    """The joint that carries a body: fixed, or its hinge or slide with limits and stiffness."""
    child, parent_name = _link_name(model, body), _link_name(model, parent)
    if model.body_jntnum[body] == 0:
        return _fixed(f"{child}_fixed", parent_name, child, origin)
    joint = int(model.body_jntadr[body])
    name = mujoco.mj_id2name(model, mujoco.mjtObj.mjOBJ_JOINT, joint)
    chain = robot.robot.joint_names.index(name)
    slide = model.jnt_type[joint] == mujoco.mjtJoint.mjJNT_SLIDE
    limited = bool(model.jnt_limited[joint])
    kind = "prismatic" if slide else ("revolute" if limited else "continuous")
    effort = _effort(model, joint)
    velocity = 0.0 if speeds is None else float(speeds[chain])
    stiffness = robot.stiffness_Nm_per_rad[chain]
    unit = "N/m" if slide else "N*m/rad"
    told = ("inf (held rigid: compliance not identified)" if not np.isfinite(stiffness) else
            f"{float(stiffness)!r} {unit} (compliance {float(1.0 / stiffness)!r} "
            f"{'m/N' if slide else 'rad/(N*m)'})")
    lines = [f"  <joint name={quoteattr(name)} type=\"{kind}\">",
             f"    <!-- testbed:stiffness_Nm_per_rad {told}; its value is the model's angle, "
             f"not the controller's -->",
             f"    {_origin(origin)}", f"    <parent link={quoteattr(parent_name)}/>",
             f"    <child link={quoteattr(child)}/>",
             f'    <axis xyz="{_numbers(model.jnt_axis[joint])}"/>']
    lower, upper = model.jnt_range[joint] if limited else (0.0, 0.0)
    limits = f'lower="{float(lower)!r}" upper="{float(upper)!r}" ' if kind != "continuous" else ""
    lines.append(f'    <limit {limits}effort="{effort!r}" velocity="{velocity!r}"/>')
    lines.append("  </joint>")
    return lines


def _effort(model: mujoco.MjModel, joint: int) -> float:
    """The largest force of the joint's actuators' force ranges, in [N*m] ([N]); 0 when none."""
    efforts = [float(np.max(np.abs(model.actuator_forcerange[a]))) for a in range(model.nu)
               if model.actuator_trnid[a, 0] == joint and model.actuator_forcelimited[a]]
    return max(efforts, default=0.0)
