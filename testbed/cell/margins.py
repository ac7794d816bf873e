"""Margins against what the planner does not know: how far each cell constraint may move on the day.

A plan is made on the nominal cell; the real one differs by the spreads the scenario states in
``[truth]`` (docs/cell.md, "Margins"): the robot's lengths and zero offsets (``length_std_mm``,
``offset_std_deg`` on the ``deviating`` parameters), the SMR's centre on the tool (``smr_std_mm``
per axis) and the tracker's registration (``registration_std_mm`` per base axis of the head,
``registration_std_deg`` about each base axis of its axes), each an independent normal error.
The arm's sag under its weight and load is not among them: the estimator's model predicts it, and
the poses given here are the commanded ones moved by that prediction
(:mod:`testbed.planning.feasibility`).

Per pose and constraint, the constraint's value is linearised in these errors, one at a time at
one standard deviation (the errors are independent, so the variances add):

- C7, the acceptance: the angle between the beam (SMR to head) and the SMR's opening axis, again
  with the SMR moved (and the tool turned) by the robot's error, with the SMR's centre moved, and
  with the head moved; the elevation: the beam's angle above the tracker's x-y plane, with the
  tracker's axes turned besides;
- C5, collisions: the nearest pair that ``CellCheck`` names, its nearest points from
  :func:`mujoco.mj_geomDistance` (``fromto``), and the change of their distance, the difference of
  the two points' displacements along the separating direction: a robot geom's point moves with
  its link, the tracker head and tripod with the head, the other obstacles not at all;
- C6, line of sight: the same for the beam and the geom nearest to it, the beam's point moving as
  the segment from the head to the SMR does at that point.

A robot error's displacement of its links is measured, not derived: a copy of the robot's file
with that one parameter deviated by its standard deviation (:func:`perturb_spec`, as the truth
places its robot) is placed at the same joint values, and each link's frame compared with the
nominal one's. The constraint's value m (the nominal margin at the predicted sag) and its standard
deviation σ give the probability Φ(m/σ) that the truth keeps the constraint, and the margin
z(p) σ that keeping it with probability p needs.
"""

from __future__ import annotations

import copy
from dataclasses import dataclass

import mujoco
import numpy as np

from testbed.cell.cell_check import CellCheck
from testbed.cell.cell_model import MM_PER_M, CellModel
from testbed.cell.margin_check import MarginCheck
from testbed.cell.scene import PREFIX
from testbed.errors import InputError
from testbed.robot.parameters import Deviation
from testbed.robot.perturbation import perturb_spec
from testbed.robot.robot_model import SMR_SITE, RobotModel
from testbed.scenario.truth_spec import TruthSpec

_TRACKER_GEOMS = (f"{PREFIX}tracker head", f"{PREFIX}tracker tripod")  # they stand with the head
_CHUNK_POSES = 512  # poses per pass: the shifted copies' frames of a pass stay a few MB
_DISTANCE_RANGE_M = 1.0  # mj_geomDistance's search range: beyond every pair CellCheck names
_TINY = 1e-12


@dataclass(frozen=True)
class CellSpreads:
    """The errors the scenario states for the cell on the day, each an independent normal one.

    Attributes:
        parameters: The robot's parameters that deviate (its geometry, the SMR's centre).
        std: Their standard deviations, each in its parameter's unit ([mm], [rad]).
        registration_std_mm: The tracker head's error per base axis, in [mm].
        registration_std_rad: The error of the tracker's axes about each base axis, in [rad].
    """

    parameters: tuple[str, ...] = ()
    std: tuple[float, ...] = ()
    registration_std_mm: float = 0.0
    registration_std_rad: float = 0.0

    @classmethod
    def of(cls, truth: TruthSpec, robot: RobotModel) -> CellSpreads:
        """The spreads ``[truth]`` states, as the truth draws its robot: each ``deviating``
        parameter by ``length_std_mm`` (a length) or ``offset_std_deg`` (any other), every
        target's centre by ``smr_std_mm`` more per axis; the registration's two spreads."""
        variance: dict[str, float] = {}
        if truth.deviating.strip():
            for spec in robot.parameter_set(truth.deviating).specs:
                std = truth.length_std_mm if spec.unit == "mm" else truth.offset_std_rad
                variance[spec.name] = std**2
        if truth.smr_std_mm > 0:
            for name in robot.parameters.named_sets["smr"]:
                variance[name] = variance.get(name, 0.0) + truth.smr_std_mm**2
        names = tuple(name for name, v in variance.items() if v > 0)
        return cls(names, tuple(float(np.sqrt(variance[n])) for n in names),
                   float(truth.registration_std_mm), float(truth.registration_std_rad))


class CellMargins:
    """The standard deviations of C5-C7 at poses of one cell, for one set of spreads.

    Not thread-safe: it holds MuJoCo data (one object per thread or process).
    """

    def __init__(self, cell: CellModel, spreads: CellSpreads) -> None:
        self.cell = cell
        self.spreads = spreads
        self._model = copy.copy(cell.model)  # its own: the beam's size changes per pose
        self._data = mujoco.MjData(self._model)
        robot = cell.robot
        self._tool_body = int(self._model.site_bodyid[cell.smr_site])
        self._shifted = [_shifted_robot(robot, name, std)
                         for name, std in zip(spreads.parameters, spreads.std, strict=True)]
        # a geom's body in the shifted copies (-1: not the robot's, it stays where it is)
        names = [self._model.body(b).name for b in range(self._model.nbody)]
        self._body_in_copy = np.full(self._model.nbody, -1)
        if self._shifted:
            copy_model = self._shifted[0][0]
            for b, name in enumerate(names):
                if b and mujoco.mj_name2id(copy_model, mujoco.mjtObj.mjOBJ_BODY, name) >= 0:
                    self._body_in_copy[b] = copy_model.body(name).id
        self._smr_in_copy = (self._shifted[0][0].site(SMR_SITE).id if self._shifted else -1)
        self._with_head = np.zeros(self._model.ngeom, dtype=bool)
        for name in _TRACKER_GEOMS:
            g = mujoco.mj_name2id(self._model, mujoco.mjtObj.mjOBJ_GEOM, name)
            if g >= 0:
                self._with_head[g] = True

    def evaluate(self, q_rad, check: CellCheck, keep_probability: float) -> MarginCheck:
        """The standard deviations of C5-C7 at each configuration, with ``check`` (the cell's
        verdicts at the same configurations) as the nominal margins.

        Args:
            q_rad: Joint configurations, shape (N, n), in [rad]: the poses as the model predicts
                the arm will stand (commanded, sagged).
            check: ``CellChecker.check(q_rad)``.
            keep_probability: The probability with which each pose must keep C5-C7.

        Raises:
            InputError: ``q_rad`` and ``check`` differ in length, or ``q_rad`` is not (N, n).
        """
        q = np.asarray(q_rad, dtype=float)
        n = self.cell.robot.n_joints
        if q.ndim != 2 or q.shape[1] != n or len(q) != len(check):
            raise InputError(f"the poses of a margin check must be the {len(check)} checked ones "
                             f"of shape (N, {n}), got shape {q.shape}")
        std = np.zeros((4, len(q)))
        for start in range(0, len(q), _CHUNK_POSES):
            rows = np.arange(start, min(start + _CHUNK_POSES, len(q)))
            std[:, rows] = self._std(q[rows], check.rows(rows))
        return MarginCheck(check, *std, float(keep_probability))

    def _std(self, q: np.ndarray, check: CellCheck):
        """σ of C5 [mm], C6 [mm], C7's acceptance and elevation [deg] at each pose, shape (4, N)."""
        nominal = self._nominal_pass(q, check)
        moves = self._moves(q, nominal)
        pair = check.collision_pair
        c5 = self._distance_std(pair[:, 0], pair[:, 1], nominal["c5"], nominal, moves)
        c6 = self._distance_std(np.full(len(q), self.cell.beam_geom), check.sight_blocker,
                                nominal["c6"], nominal, moves, beam=True)
        return (c5, c6, *self._angle_std(nominal, moves))

    # -- passes over the poses -------------------------------------------------------------------

    def _nominal_pass(self, q: np.ndarray, check: CellCheck) -> dict:
        """Per pose in the nominal cell: the SMR (N, 3) [m], its opening axis (N, 3), every body's
        frame (N, nbody, 3) [m] and (N, nbody, 3, 3), and the nearest points (N, 6) [m] and signed
        distance (N,) [m] of C5's pair and of C6's beam and blocker (NaN where none is named)."""
        m, d = self._model, self._data
        site = self.cell.smr_site
        beam = self.cell.beam_geom
        out = {"smr": np.empty((len(q), 3)), "axis": np.empty((len(q), 3)),
               "xpos": np.empty((len(q), m.nbody, 3)), "xmat": np.empty((len(q), m.nbody, 9))}
        for key in ("c5", "c6"):
            out[key] = (np.full((len(q), 6), np.nan), np.full(len(q), np.nan))
        qpos = d.qpos[: q.shape[1]]
        for i, qi in enumerate(q):
            qpos[:] = qi
            mujoco.mj_kinematics(m, d)
            out["smr"][i], out["axis"][i] = d.site_xpos[site], d.site_xmat[site][2::3]
            out["xpos"][i], out["xmat"][i] = d.xpos, d.xmat
            g1, g2 = (int(g) for g in check.collision_pair[i])
            if g1 >= 0:
                out["c5"][1][i] = mujoco.mj_geomDistance(m, d, g1, g2, _DISTANCE_RANGE_M,
                                                         out["c5"][0][i])
            blocker = int(check.sight_blocker[i])
            if blocker >= 0 and self._place_beam(out["smr"][i]):
                out["c6"][1][i] = mujoco.mj_geomDistance(m, d, beam, blocker, _DISTANCE_RANGE_M,
                                                         out["c6"][0][i])
        out["xmat"] = out["xmat"].reshape(len(q), m.nbody, 3, 3)
        return out

    def _place_beam(self, smr: np.ndarray) -> bool:
        """The beam capsule from the head to ``beam_standoff_mm`` short of the SMR, written into
        the model and data; False where the SMR is at the head."""
        beam, head = self.cell.beam_geom, self.cell.head_m
        length = float(np.linalg.norm(smr - head))
        if length < _TINY:
            return False
        u = (smr - head) / length
        half = max((length - self.cell.cell.beam_standoff_mm / MM_PER_M) / 2, 1e-6)
        self._model.geom_size[beam, 1] = half
        self._model.geom_rbound[beam] = half + self._model.geom_size[beam, 0]
        self._data.geom_xpos[beam] = head + u * half
        self._data.geom_xmat[beam] = _frame_along(u)
        return True

    def _moves(self, q: np.ndarray, nominal: dict) -> dict:
        """Per error at one standard deviation (K of them, the robot's P first): the SMR's
        displacement (K, N, 3) [m], the opening axis' change (K, N, 3), the head's displacement
        (K, 3) [m], the change of the tracker's z axis (K, 3), and the robot errors' link frames
        (P, N, nbody, 3) [m] and (P, N, nbody, 3, 3) in the shifted copies."""
        p, n, nbody = len(self._shifted), len(q), self._model.nbody
        robot_bodies = np.flatnonzero(self._body_in_copy >= 0)
        ids = self._body_in_copy[robot_bodies]
        frames_pos = np.zeros((p, n, nbody, 3))
        frames_rot = np.zeros((p, n, nbody, 3, 3))
        smr = np.empty((p, n, 3))
        for k, (model, data) in enumerate(self._shifted):
            xpos, xmat = np.empty((n, model.nbody, 3)), np.empty((n, model.nbody, 9))
            for i, qi in enumerate(q):
                data.qpos[:] = qi
                mujoco.mj_kinematics(model, data)
                xpos[i], xmat[i] = data.xpos, data.xmat
                smr[k, i] = data.site_xpos[self._smr_in_copy]
            frames_pos[k][:, robot_bodies] = xpos[:, ids]
            frames_rot[k][:, robot_bodies] = xmat[:, ids].reshape(n, len(ids), 3, 3)
        tool = self._tool_body
        turned = frames_rot[:, :, tool] @ np.swapaxes(nominal["xmat"][:, tool], -1, -2)
        axis = nominal["axis"]
        d_axis = np.einsum("knab,nb->kna", turned, axis) - axis
        spreads = self.spreads
        zero = np.zeros((6, n, 3))
        z_axis = self.cell.tracker.rotation[:, 2]
        turns = [_turn(e, spreads.registration_std_rad) @ z_axis - z_axis for e in np.eye(3)]
        return {
            "smr": np.concatenate([smr - nominal["smr"], zero]),
            "axis": np.concatenate([d_axis, zero]),
            "head": np.concatenate([np.zeros((p, 3)),
                                    spreads.registration_std_mm / MM_PER_M * np.eye(3),
                                    np.zeros((3, 3))]),
            "z_axis": np.concatenate([np.zeros((p + 3, 3)), np.asarray(turns)]),
            "frames": (frames_pos, frames_rot),
        }

    def _point_moves(self, geoms: np.ndarray, points: np.ndarray, nominal: dict, moves: dict):
        """The displacement (K, N, 3) [m] of a point (N, 3) fixed to each pose's geom, per error:
        with its link (a robot geom), with the head (the tracker's), or none."""
        k, n = len(moves["head"]), len(points)
        out = np.zeros((k, n, 3))
        rows = np.arange(n)
        bodies = self._model.geom_bodyid[geoms]
        on_robot = self._body_in_copy[bodies] >= 0
        if on_robot.any():
            r, b = rows[on_robot], bodies[on_robot]
            x, rot = nominal["xpos"][r, b], nominal["xmat"][r, b]
            local = np.einsum("nba,nb->na", rot, points[r] - x)  # Rᵀ (p - x)
            positions, rotations = moves["frames"]
            out[: len(positions), r] = (positions[:, r, b]
                                        + np.einsum("knab,nb->kna", rotations[:, r, b], local)
                                        - points[r])
        with_head = self._with_head[geoms]
        out[:, with_head] = moves["head"][:, None, :]
        return out

    def _distance_std(self, g1, g2, nearest, nominal: dict, moves: dict, beam: bool = False):
        """σ of the signed distances of pairs of geoms, shape (N,) [mm] (0 where none is named):
        the two nearest points' displacements along the separating direction. On the beam
        (``beam``: g1 is the beam), the point moves as the segment from the head to the SMR does
        there."""
        fromto, distance = nearest
        out = np.zeros(len(distance))
        rows = np.isfinite(distance)
        if not rows.any():
            return out
        a, b = fromto[rows, :3], fromto[rows, 3:]
        gap = b - a
        size = np.linalg.norm(gap, axis=1)
        normal = np.where(size[:, None] > _TINY, gap / np.maximum(size, _TINY)[:, None], 0.0)
        normal *= np.where(distance[rows] >= 0, 1.0, -1.0)[:, None]  # overlapping: the other way
        sub = {key: nominal[key][rows] for key in ("smr", "xpos", "xmat")}
        moves_sub = moves | {"smr": moves["smr"][:, rows]}
        moves_sub["frames"] = tuple(f[:, rows] for f in moves["frames"])
        far = self._point_moves(np.asarray(g2)[rows], b, sub, moves_sub)
        if beam:
            head = self.cell.head_m
            along = sub["smr"] - head
            t = np.clip(np.sum((a - head) * along, axis=1) / np.sum(along**2, axis=1), 0.0, 1.0)
            near = (1.0 - t)[None, :, None] * moves["head"][:, None, :] + t[None, :, None] \
                * moves_sub["smr"]
        else:
            near = self._point_moves(np.asarray(g1)[rows], a, sub, moves_sub)
        change = np.einsum("kna,na->kn", far - near, normal)
        out[rows] = np.sqrt(np.sum(change**2, axis=0)) * MM_PER_M
        return out

    def _angle_std(self, nominal: dict, moves: dict):
        """σ of the acceptance's and the elevation's margins, shape (N,) [deg], each error's
        change taken exactly (the angle is not differentiable where the beam is along the axis)."""
        head, smr, axis = self.cell.head_m, nominal["smr"], nominal["axis"]
        tracker = self.cell.tracker
        to_head = head + moves["head"][:, None, :] - (smr + moves["smr"])  # (K, N, 3)
        to_head /= np.linalg.norm(to_head, axis=-1, keepdims=True)
        beam = (head - smr) / np.linalg.norm(head - smr, axis=-1, keepdims=True)
        opening = axis + moves["axis"]
        opening /= np.linalg.norm(opening, axis=-1, keepdims=True)
        incidence = np.arccos(np.clip(np.sum(to_head * opening, axis=-1), -1.0, 1.0))
        c7 = np.rad2deg(incidence - np.arccos(np.clip(np.sum(beam * axis, axis=-1), -1.0, 1.0)))
        elevation = np.zeros(len(smr))
        if tracker.elevation_range_deg is not None:
            z_axis = tracker.rotation[:, 2] + moves["z_axis"][:, None, :]
            up = np.arcsin(np.clip(-np.sum(to_head * z_axis, axis=-1), -1.0, 1.0))
            level = np.arcsin(np.clip(-beam @ tracker.rotation[:, 2], -1.0, 1.0))
            elevation = np.sqrt(np.sum(np.rad2deg(up - level) ** 2, axis=0))
        return np.sqrt(np.sum(c7**2, axis=0)), elevation


def _shifted_robot(robot: RobotModel, name: str, std: float):
    """The robot's file with one parameter deviated by ``std``, compiled, and its data."""
    spec = perturb_spec(robot.spec(), Deviation.from_dict({name: std}, robot.parameters), robot)
    model = spec.compile()
    return model, mujoco.MjData(model)


def _frame_along(u: np.ndarray) -> np.ndarray:
    """A rotation whose z axis is ``u``, shape (9,), row-major."""
    quat, rotation = np.empty(4), np.empty(9)
    mujoco.mju_quatZ2Vec(quat, u)
    mujoco.mju_quat2Mat(rotation, quat)
    return rotation


def _turn(axis: np.ndarray, angle_rad: float) -> np.ndarray:
    """Rot(axis, angle), shape (3, 3)."""
    k = np.array([[0.0, -axis[2], axis[1]], [axis[2], 0.0, -axis[0]], [-axis[1], axis[0], 0.0]])
    return np.eye(3) + np.sin(angle_rad) * k + (1.0 - np.cos(angle_rad)) * k @ k
