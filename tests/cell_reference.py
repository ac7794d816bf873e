"""The cell's constraints the slow way, for the tests: MuJoCo pose by pose, nothing batched or filtered.

Two references, each independent of a part of :mod:`testbed.cell`:

- :func:`forward_contacts`: the cell's own compiled model, the beam placed through its free joint,
  a full ``mj_forward`` per pose and its contact list (checks the kinematics-only passes, the
  beam's pose written straight into the data, the threads and the reduction);
- :class:`PairDistances`: a scene built here from the robot's file and the cell's numbers with
  plain MuJoCo geoms (the robot's boxes stay boxes), the pairs listed here from the body tree,
  one ``mj_geomDistance`` per pair and one ``mj_ray`` per pose (checks the scene, its collision
  filter and its convex hulls).
"""

from __future__ import annotations

import copy

import mujoco
import numpy as np

from testbed.cell.scene import BEAM_BODY, BEAM_GEOM
from testbed.robot.robot_model import SMR_SITE

MM = 1e-3
G = mujoco.mjtGeom


def beam_pose(head_m, smr_m, standoff_m):
    """The beam capsule's centre, quaternion (z along the beam) and half-length, one pose."""
    u = (smr_m - head_m) / np.linalg.norm(smr_m - head_m)
    half = max((np.linalg.norm(smr_m - head_m) - standoff_m) / 2, 1e-6)
    quat = np.zeros(4)
    mujoco.mju_quatZ2Vec(quat, u)
    return head_m + half * u, quat, half


def forward_contacts(cell, q, clearance_mm):
    """Per pose the least C5 value and least C6 distance, in [mm], from mj_forward's contacts (inf
    where none), and the SMR positions [m] and opening axes."""
    m = copy.copy(cell.model)  # its own: the beam's size changes per pose
    d = mujoco.MjData(m)
    beam = m.geom(BEAM_GEOM).id
    free = m.jnt_qposadr[m.body_jntadr[m.body(BEAM_BODY).id]]
    radius = m.geom_size[beam, 0]
    c5, c6 = np.full(len(q), np.inf), np.full(len(q), np.inf)
    smr, axis = np.empty((len(q), 3)), np.empty((len(q), 3))
    for i, qi in enumerate(q):
        d.qpos[: len(qi)] = qi
        mujoco.mj_forward(m, d)
        smr[i] = d.site(SMR_SITE).xpos
        axis[i] = d.site(SMR_SITE).xmat.reshape(3, 3)[:, 2]
        centre, quat, half = beam_pose(cell.head_m, smr[i], cell.cell.beam_standoff_mm * MM)
        d.qpos[free : free + 7] = np.concatenate([centre, quat])
        m.geom_size[beam, 1] = half
        m.geom_rbound[beam] = m.geom_aabb[beam, 5] = half + radius
        mujoco.mj_forward(m, d)
        for contact in d.contact:
            if beam in contact.geom:
                c6[i] = min(c6[i], contact.dist / MM)
            else:
                c5[i] = min(c5[i], contact.dist / MM - clearance_mm)
    return c5, c6, smr, axis


class PairDistances:
    """The robot's file, the cell's obstacles and the beam as plain geoms, and the pairs to check.

    With ``hulls``, every box is made the convex mesh of its corners here (so that
    ``mj_geomDistance`` measures it with GJK; its capsule-box collider is wrong for long
    capsules), else it stays a box (for ``mj_ray``, which intersects boxes exactly).
    """

    def __init__(self, robot, cell, tracker, hulls: bool):
        spec = robot.spec()
        world = spec.worldbody
        robot_geoms = [g for b in spec.bodies[1:] for g in b.geoms if g.contype or g.conaffinity]
        for k, geom in enumerate(robot_geoms):
            geom.name = f"robot{k}"
        world.add_geom(name="floor", type=G.mjGEOM_PLANE, size=[0, 0, 1])
        for k, box in enumerate(cell.boxes):
            quat = np.zeros(4)
            mujoco.mju_mat2Quat(quat, box.rotation.ravel())
            world.add_geom(name=f"box{k}", type=G.mjGEOM_BOX, size=np.multiply(box.half_size_mm, MM),
                           pos=np.multiply(box.centre_mm, MM), quat=quat)
        head = tracker.head_mm * MM
        radius = cell.tracker_head_radius_mm * MM
        top = head[2] - radius
        world.add_geom(name="tripod", type=G.mjGEOM_CYLINDER, pos=[head[0], head[1], top / 2],
                       size=[cell.tripod_radius_mm * MM, top / 2, 0])
        world.add_body(name="head", pos=head).add_geom(name="head", type=G.mjGEOM_SPHERE,
                                                         size=[radius, 0, 0])
        world.add_body(name="beam", mocap=True).add_geom(
            name="beam", type=G.mjGEOM_CAPSULE, size=[cell.beam_clearance_mm * MM, 1, 0], group=5)
        spec.site(SMR_SITE).quat = _z_to(np.asarray(tracker.smr_axis))
        for geom in spec.geoms if hulls else ():
            if geom.type == G.mjGEOM_BOX and (geom.contype or geom.conaffinity):
                corners = np.array([[x, y, z] for x in (-1, 1) for y in (-1, 1) for z in (-1, 1)])
                spec.add_mesh(name=f"hull {geom.name}", uservert=(corners * geom.size).ravel())
                geom.type, geom.meshname = G.mjGEOM_MESH, f"hull {geom.name}"
        self.model = m = spec.compile()
        self.data = mujoco.MjData(m)
        self.cell, self.head_m = cell, head
        ids = [m.geom(f"robot{k}").id for k in range(len(robot_geoms))]
        obstacles = [m.geom(n).id for n in ["floor", "tripod", "head"]
                     + [f"box{k}" for k in range(len(cell.boxes))]]
        weld, parent = m.body_weldid, m.body_parentid
        link = weld[m.geom_bodyid]  # the bodies welded together are one link

        def adjacent(a, b):
            return weld[parent[link[a]]] == link[b] or weld[parent[link[b]]] == link[a]

        moving = [g for g in ids if link[g] != 0]
        self.c5_pairs = [(a, o) for a in moving for o in obstacles] + [
            (a, b) for a in ids for b in ids
            if a < b and link[a] != link[b] and (link[a] or link[b]) and not adjacent(a, b)]
        self.beam = m.geom("beam").id
        self.c6_geoms = ids + [o for o in obstacles if o != m.geom("head").id]
        self.head_body = m.body("head").id

    def _place(self, qi):
        """The robot at ``qi`` and the beam on it; returns the SMR and the beam's checked length."""
        m, d = self.model, self.data
        d.qpos[:] = qi
        mujoco.mj_forward(m, d)
        smr = d.site(SMR_SITE).xpos.copy()
        standoff = self.cell.beam_standoff_mm * MM
        mocap = m.body_mocapid[m.body("beam").id]
        d.mocap_pos[mocap], d.mocap_quat[mocap], m.geom_size[self.beam, 1] = beam_pose(
            self.head_m, smr, standoff)
        mujoco.mj_forward(m, d)
        return smr, np.linalg.norm(smr - self.head_m) - standoff

    def margins(self, q, clearance_mm):
        """Per pose, the least C5 value and the least C6 capsule distance, in [mm]."""
        m, d = self.model, self.data
        c5, c6 = np.empty(len(q)), np.empty(len(q))
        for i, qi in enumerate(q):
            self._place(qi)
            c5[i] = min(mujoco.mj_geomDistance(m, d, a, b, 10.0, None) for a, b in self.c5_pairs)
            c6[i] = min(mujoco.mj_geomDistance(m, d, self.beam, g, 10.0, None)
                        for g in self.c6_geoms)
        return c5 / MM - clearance_mm, c6 / MM

    def ray_blocked(self, q):
        """Per pose, whether one ray from the head towards the SMR hits a robot or cell geom
        before the standoff."""
        m, d = self.model, self.data
        blocked = np.empty(len(q), bool)
        groups = np.array([1, 0, 0, 1, 0, 0], np.uint8)  # the cell's geoms and the robot's collision
        for i, qi in enumerate(q):
            smr, length = self._place(qi)
            along = (smr - self.head_m) / np.linalg.norm(smr - self.head_m)
            hit = mujoco.mj_ray(m, d, self.head_m, along, groups, 1, self.head_body, None)
            blocked[i] = 0 <= hit <= length
        return blocked


def _z_to(axis):
    quat = np.zeros(4)
    mujoco.mju_quatZ2Vec(quat, axis / np.linalg.norm(axis))
    return quat
