"""The work cell as a MuJoCo scene: the robot's collision geometry, the obstacles, the tracker, the beam.

Built with ``MjSpec`` from the robot's own file (:meth:`RobotModel.spec`) and a scenario's
``[cell]`` and ``[tracker]``, in [m] as MuJoCo wants (the scenario's numbers are in [mm]):

- the robot's colliding geoms (menagerie's ``collision`` class, group 3) are the robot. Visual
  geoms stay visual; masses, joints and sites (but the ``smr`` site's orientation) are the file's,
  so the robot's kinematics are unchanged;
- every box (the robot's, the cell's, the user's) becomes a convex mesh of its eight corners, the
  same solid, so that MuJoCo measures it with its general convex solver (GJK, exact to 1 µm):
  its dedicated box colliders are not fit for distances (on random KR 270 poses the box-box one
  reported separated boxes up to 19 mm off, and the capsule-box one put a beam crossing a link's
  box by 75 mm at 11 mm from it);
- the cell: the floor, the ``[cell]`` boxes, cylinders and spheres, the tracker's tripod, and the
  colliding geoms of the user's own MJCF file (and any of the robot file's world body);
- a body ``tracker`` at ``[tracker] position_mm`` turned by its rotation, holding the head (a
  sphere) and the site ``tracker_head`` at the beam's pivot;
- the ``smr`` site turned so that its z axis is ``[tracker] smr_axis`` (in the tool frame);
- the beam: a capsule of radius ``beam_clearance_mm`` in a free body (after the robot's joints in
  ``qpos``), placed and sized per pose by :mod:`testbed.cell.cell_checker` from the head to
  ``beam_standoff_mm`` short of the SMR.

Which pairs collide is set by contype/conaffinity bits: the robot with itself, the cell and the
beam; the beam with the robot and the cell (not the tracker head it starts in); the cell never
with itself. Adjacent links are excluded explicitly (MuJoCo's own parent filter skips a link
whose parent is welded to the world, as the KR 270's first link is); geoms of one body, or of
bodies welded together (the tool and the flange), never collide.
"""

from __future__ import annotations

import itertools
from pathlib import Path

import mujoco
import numpy as np

from testbed.errors import InputError
from testbed.robot.model_file import SMR_SITE
from testbed.robot.robot_model import RobotModel
from testbed.scenario.cell_spec import Box, CellSpec, Cylinder
from testbed.scenario.tracker import TrackerSpec

ROBOT_BIT, CELL_BIT, BEAM_BIT = 1, 2, 4
_CELL_GROUP = 0  # drawn by default, like the robot's visual geoms
_BEAM_GROUP = 5  # hidden by default; a snapshot draws the beam itself
_TRACKER_BODY = "tracker"
TRACKER_HEAD_SITE = "tracker_head"
BEAM_BODY = "beam"
BEAM_GEOM = "beam"
PREFIX = "cell/"
FLOOR_GEOM = f"{PREFIX}floor"
_M_PER_MM = 1e-3
_GEOM = mujoco.mjtGeom


def build_spec(robot: RobotModel, cell: CellSpec, tracker: TrackerSpec,
               arm: mujoco.MjSpec | None = None) -> tuple[mujoco.MjSpec, dict]:
    """The cell's scene (see the module) and what messages call each colliding geom.

    Args:
        arm: The robot's specification to place in the cell (default: ``robot.spec()``, the
            nominal file; the truth side gives its perturbed one).

    Returns:
        The specification, and ``{geom name: label}`` for every geom that collides
        (``"link_3 collision geom 2"``, ``"box 'fixture table'"``, ``"the tracker head"``).

    Raises:
        InputError: the ``[cell] mjcf`` file is missing, unreadable or has joints.
    """
    spec, labels = robot_spec(robot, cell.floor, arm)
    labels |= _obstacles(spec, cell)
    labels |= _tracker(spec, cell, tracker)
    labels |= _user_scene(spec, cell.mjcf)
    _orient_smr(spec, tracker.smr_axis)
    beam = spec.worldbody.add_body(name=BEAM_BODY)
    beam.add_freejoint()  # a moving body: MuJoCo never collides a mocap body with the world's geoms
    _collides(beam.add_geom(name=BEAM_GEOM, type=_GEOM.mjGEOM_CAPSULE, group=_BEAM_GROUP,
                            size=[cell.beam_clearance_mm * _M_PER_MM, 0.5, 0],
                            rgba=[0.1, 0.9, 0.2, 0.5]), BEAM_BIT, ROBOT_BIT | CELL_BIT)
    spec.add_exclude(bodyname1=_TRACKER_BODY, bodyname2=BEAM_BODY)
    return spec, labels


def _collides(geom, contype: int, conaffinity: int):
    geom.contype, geom.conaffinity = contype, conaffinity
    return geom


def robot_spec(robot: RobotModel, floor: bool,
               arm: mujoco.MjSpec | None = None) -> tuple[mujoco.MjSpec, dict]:
    """The robot's colliding geoms (see the module) and, with ``floor``, the plane z = 0 of the base
    frame, which the robot's base stands on (a world geom: MuJoCo never checks it against the
    bodies welded to the world); and what messages call each colliding geom. ``arm`` is the
    robot's specification, edited in place (default: a fresh ``robot.spec()``)."""
    spec = robot.spec() if arm is None else arm
    labels = _robot_geoms(spec)
    if floor:
        _collides(spec.worldbody.add_geom(name=FLOOR_GEOM, type=_GEOM.mjGEOM_PLANE, size=[0, 0, 0.05],
                                          group=_CELL_GROUP, rgba=[0.3, 0.35, 0.4, 1]), CELL_BIT,
                  ROBOT_BIT | BEAM_BIT)
        labels[FLOOR_GEOM] = "the floor"
    return spec, labels


def _robot_geoms(spec: mujoco.MjSpec) -> dict:
    """Mark the robot's colliding geoms (boxes made meshes), exclude adjacent links, name them."""
    labels = {}
    for body in spec.bodies:
        if body.name == "world":
            continue
        if body.parent.name != "world":
            spec.add_exclude(bodyname1=body.parent.name, bodyname2=body.name)
        colliding = [g for g in body.geoms if g.contype or g.conaffinity]
        for k, geom in enumerate(colliding, start=1):
            geom.name = geom.name or f"{body.name}/collision{k}"
            labels[geom.name] = f"{body.name} collision geom {k}"
            _collides(geom, ROBOT_BIT, ROBOT_BIT | CELL_BIT | BEAM_BIT)
            _hull(spec, geom)
    for k, geom in enumerate(spec.worldbody.geoms, start=1):  # a robot file's own world geoms
        if geom.contype or geom.conaffinity:
            geom.name = geom.name or f"world/collision{k}"
            labels[geom.name] = f"the robot file's world geom '{geom.name}'"
            _collides(geom, CELL_BIT, ROBOT_BIT | BEAM_BIT)
            _hull(spec, geom)
    return labels


def _hull(spec: mujoco.MjSpec, geom) -> None:
    """Make a box geom the convex mesh of its eight corners (any other geom stays as it is)."""
    if geom.type != _GEOM.mjGEOM_BOX:
        return
    if not np.isnan(geom.fromto[0]):  # a box along a segment, as MuJoCo places one: z along it
        start, end = np.asarray(geom.fromto[:3]), np.asarray(geom.fromto[3:])
        quat = np.zeros(4)
        mujoco.mju_quatZ2Vec(quat, start - end)
        geom.pos, geom.quat = (start + end) / 2, quat
        geom.size = [geom.size[0], geom.size[1], np.linalg.norm(end - start) / 2]
        geom.fromto = [np.nan] * 6
    corners = np.array(list(itertools.product((-1.0, 1.0), repeat=3))) * geom.size
    spec.add_mesh(name=f"{PREFIX}hull/{geom.name}", uservert=corners.ravel().tolist())
    geom.type, geom.meshname = _GEOM.mjGEOM_MESH, f"{PREFIX}hull/{geom.name}"


def _obstacles(spec: mujoco.MjSpec, cell: CellSpec) -> dict:
    """The ``[cell]`` obstacles, world geoms in [m]."""
    labels = {}
    world = spec.worldbody
    for obstacle in cell.obstacles:
        name = f"{PREFIX}{obstacle.name}"
        if isinstance(obstacle, Box):
            geom = world.add_geom(name=name, type=_GEOM.mjGEOM_BOX,
                                  size=np.multiply(obstacle.half_size_mm, _M_PER_MM),
                                  pos=np.multiply(obstacle.centre_mm, _M_PER_MM),
                                  quat=_quaternion(obstacle.rotation))
            kind = "box"
        elif isinstance(obstacle, Cylinder):
            low, high = np.multiply(obstacle.z_range_mm, _M_PER_MM)
            x, y = np.multiply(obstacle.centre_xy_mm, _M_PER_MM)
            geom = world.add_geom(name=name, type=_GEOM.mjGEOM_CYLINDER,
                                  size=[obstacle.radius_mm * _M_PER_MM, (high - low) / 2, 0],
                                  pos=[x, y, (low + high) / 2])
            kind = "cylinder"
        else:
            geom = world.add_geom(name=name, type=_GEOM.mjGEOM_SPHERE,
                                  size=[obstacle.radius_mm * _M_PER_MM, 0, 0],
                                  pos=np.multiply(obstacle.centre_mm, _M_PER_MM))
            kind = "sphere"
        geom.group, geom.rgba = _CELL_GROUP, [0.55, 0.55, 0.6, 1]
        _collides(geom, CELL_BIT, ROBOT_BIT | BEAM_BIT)
        _hull(spec, geom)
        labels[name] = f"{kind} '{obstacle.name}'"
    return labels


def _tracker(spec: mujoco.MjSpec, cell: CellSpec, tracker: TrackerSpec) -> dict:
    """The tracker body (head sphere, ``tracker_head`` site) and its tripod down to the floor."""
    labels = {}
    head_m = tracker.head_mm * _M_PER_MM
    body = spec.worldbody.add_body(name=_TRACKER_BODY, pos=head_m, quat=_quaternion(tracker.rotation))
    body.add_site(name=TRACKER_HEAD_SITE, size=[0.02, 0, 0], rgba=[0.1, 0.9, 0.2, 1])
    radius_m = cell.tracker_head_radius_mm * _M_PER_MM
    if radius_m > 0:
        _collides(body.add_geom(name=f"{PREFIX}tracker head", type=_GEOM.mjGEOM_SPHERE,
                                size=[radius_m, 0, 0], group=_CELL_GROUP, rgba=[0.9, 0.9, 0.9, 1]),
                  CELL_BIT, ROBOT_BIT)
        labels[f"{PREFIX}tracker head"] = "the tracker head"
    top_m = head_m[2] - radius_m
    if cell.tripod_radius_mm > 0 and top_m > 0:
        _collides(spec.worldbody.add_geom(
            name=f"{PREFIX}tracker tripod", type=_GEOM.mjGEOM_CYLINDER, group=_CELL_GROUP,
            size=[cell.tripod_radius_mm * _M_PER_MM, top_m / 2, 0],
            pos=[head_m[0], head_m[1], top_m / 2], rgba=[0.2, 0.2, 0.22, 1]), CELL_BIT,
            ROBOT_BIT | BEAM_BIT)
        labels[f"{PREFIX}tracker tripod"] = "the tracker tripod"
    return labels


def _user_scene(spec: mujoco.MjSpec, mjcf: str) -> dict:
    """The colliding geoms of the user's own MJCF file of fixed geometry, as obstacles."""
    if not mjcf:
        return {}
    path = Path(mjcf)
    if not path.is_file():
        raise InputError(f"[cell] mjcf = {mjcf!r} does not exist; give the path of an MJCF file "
                         f"of the cell's fixed geometry, or '' for none")
    try:
        user = mujoco.MjSpec.from_file(str(path))
    except ValueError as exc:
        raise InputError(f"[cell] mjcf = {mjcf!r}: MuJoCo cannot read it ({exc}); fix the file") \
            from None
    if user.joints:
        names = ", ".join(j.name or "unnamed" for j in user.joints)
        raise InputError(f"[cell] mjcf = {mjcf!r} has joints ({names}); the cell's own geometry "
                         f"must be fixed: remove them")
    labels = {}
    for k, geom in enumerate(user.geoms, start=1):
        if geom.contype or geom.conaffinity:
            geom.name = geom.name or f"geom{k}"
            labels[f"{PREFIX}mjcf/{geom.name}"] = f"'{geom.name}' of {path.name}"
            _collides(geom, CELL_BIT, ROBOT_BIT | BEAM_BIT)
            _hull(user, geom)
    spec.attach(user, prefix=f"{PREFIX}mjcf/", frame=spec.worldbody.add_frame())
    return labels


def _orient_smr(spec: mujoco.MjSpec, smr_axis) -> None:
    """Turn the ``smr`` site so that its z axis is the SMR's opening axis in the tool frame."""
    site = spec.site(SMR_SITE)
    z = np.array([0.0, 0.0, 1.0])
    axis = np.asarray(smr_axis, dtype=float)
    turn = np.cross(z, axis)
    if np.linalg.norm(turn) < 1e-12:  # along z, or against it: half a turn about x
        site.quat = [1.0, 0.0, 0.0, 0.0] if axis[2] > 0 else [0.0, 1.0, 0.0, 0.0]
        return
    angle = np.arctan2(np.linalg.norm(turn), z @ axis)
    site.quat = [np.cos(angle / 2), *(np.sin(angle / 2) * turn / np.linalg.norm(turn))]


def _quaternion(rotation: np.ndarray) -> list[float]:
    quat = np.zeros(4)
    mujoco.mju_mat2Quat(quat, np.ascontiguousarray(rotation, dtype=float).ravel())
    return quat.tolist()
