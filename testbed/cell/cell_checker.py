"""C5-C7 checked by MuJoCo at a batch of joint configurations, threaded over poses.

Per pose, :func:`mujoco.mj_kinematics` places the robot (no dynamics: nothing else is needed) and
:func:`mujoco.mj_collision` reports every pair of geoms the cell checks (:mod:`testbed.cell.scene`
sets which) that is nearer than its margin, with MuJoCo's signed distance:

- C5, collisions: a pair of the robot with the cell or with itself (adjacent links excepted),
  signed distance >= ``clearance_mm``;
- C6, line of sight: the beam, a capsule of radius ``beam_clearance_mm`` from the tracker head
  to ``beam_standoff_mm`` short of the SMR centre, touches nothing (its distance, the segment's
  distance minus the radius, >= 0). The last stretch is the tool's: its nest holds the SMR there
  (the KR 270's tool holds it in a capsule that reaches 28 mm out along the opening axis), and
  whether the beam enters the SMR's opening is C7's question; the tracker head the beam starts in
  is not checked against it;
- C7, acceptance: the angle between the beam (SMR to head) and the ``smr`` site's z axis, the
  opening axis, <= the half-angle; and the beam's elevation in the tracker frame inside
  ``[tracker] elevation_range_deg`` where the scenario gives one.

Each pose takes two kinematics passes: the first finds the SMR (the beam's far end), the beam's
placement is then computed for the whole batch at once, and the second places the beam (its
geom's pose and size written directly) before the collision pass. Each thread has its own copy of
the model (the beam's size changes per pose) and of the data; MuJoCo releases the GIL in its
calls, so threads overlap there.

:meth:`CellChecker.feasible` gives the verdicts alone, as the planners' sampler asks for them, at
a fraction of the cost: C7 first, from the first pass (a pose it refuses never reaches the
collision pass), then the collision pass on a copy of the model whose margins are the
constraints' thresholds themselves (every geom half of ``clearance_mm``, the beam minus that, so
that a pair of C5 is reported nearer than ``clearance_mm`` and one of the beam's when it
touches), where a pose holds exactly when MuJoCo reports no contact: no contact is read, and
GJK stops at the threshold instead of measuring to the report range.
"""

from __future__ import annotations

import copy
from concurrent.futures import ThreadPoolExecutor

import mujoco
import numpy as np

from testbed.cell.cell_check import CellCheck
from testbed.cell.cell_model import MM_PER_M, REPORT_RANGE_MM, CellModel, set_check_options
from testbed.errors import InputError

_MIN_POSES_PER_THREAD = 256  # below this a batch is checked in the calling thread
_TINY_M = 1e-6  # the shortest beam the capsule is given, in [m]


class CellChecker:
    """Checks batches of poses against one cell, in ``threads`` threads.

    Not itself thread-safe: one caller at a time (its threads are its own). Close it (or use it
    as a context manager) to stop its threads.
    """

    def __init__(self, cell: CellModel, threads: int = 1) -> None:
        if not isinstance(threads, int) or threads < 1:
            raise InputError(f"threads = {threads!r} must be a whole number >= 1")
        self.cell = cell
        self._workers = [_Worker(cell) for _ in range(threads)]
        self._pool = ThreadPoolExecutor(threads) if threads > 1 else None

    def __enter__(self) -> CellChecker:
        return self

    def __exit__(self, *exc) -> None:
        self.close()

    def close(self) -> None:
        if self._pool is not None:
            self._pool.shutdown()

    def check(self, q_rad) -> CellCheck:
        """C5-C7 at each configuration.

        Args:
            q_rad: Joint configurations, shape (N, n), in [rad] ([m] for a slide).

        Raises:
            InputError: ``q_rad`` is not (N, n) finite numbers.
        """
        q = self._poses(q_rad)
        chunks = self._chunks(q)
        parts = self._map(_Worker.run, chunks)
        return _verdicts(self.cell, parts, np.cumsum([0] + [len(c) for c in chunks]), len(q))

    def feasible(self, q_rad) -> np.ndarray:
        """Whether C5, C6 and C7 all hold at each configuration, shape (N,): ``check(q_rad).feasible``
        without the margins, at a fraction of the cost (see the module).

        Args:
            q_rad: Joint configurations, shape (N, n), in [rad] ([m] for a slide).

        Raises:
            InputError: ``q_rad`` is not (N, n) finite numbers.
        """
        q = self._poses(q_rad)
        return np.concatenate(self._map(_Worker.feasible, self._chunks(q)))

    def _poses(self, q_rad) -> np.ndarray:
        q = np.asarray(q_rad, dtype=float)
        n = self.cell.robot.n_joints
        if q.ndim != 2 or q.shape[1] != n or not np.all(np.isfinite(q)):
            raise InputError(f"the poses to check must be finite joint values of shape (N, {n}), "
                             f"got shape {q.shape}")
        return q

    def _chunks(self, q: np.ndarray) -> list[np.ndarray]:
        if self._pool is not None and len(q) >= _MIN_POSES_PER_THREAD * len(self._workers):
            return np.array_split(q, len(self._workers))
        return [q]

    def _map(self, method, chunks: list[np.ndarray]) -> list:
        if len(chunks) == 1:
            return [method(self._workers[0], chunks[0])]
        return list(self._pool.map(method, self._workers, chunks))


class _Worker:
    """One thread's copies of the cell's model and data: the checks' (margins to the report range)
    and the verdicts' (margins at the thresholds, see the module)."""

    def __init__(self, cell: CellModel) -> None:
        self.cell = cell
        self.model = copy.copy(cell.model)  # its own: the beam's size changes per pose
        self.data = mujoco.MjData(self.model)
        self.verdict_model = copy.copy(cell.model)
        clearance_m = cell.cell.clearance_mm / MM_PER_M
        set_check_options(self.verdict_model, clearance_m)
        # a pair's margin is the sum of its geoms': the beam's pairs are reported from touching
        self.verdict_model.geom_margin[cell.beam_geom] = -clearance_m / 2
        self.verdict_data = mujoco.MjData(self.verdict_model)
        # the beam's bounding sphere plus its margin may not be negative (MuJoCo's broadphase)
        self.least_rbound_m = clearance_m / 2

    def run(self, q: np.ndarray):
        """Both passes over ``q``: the SMR frames, then the contacts (pose, geoms, distance)."""
        m, d = self.model, self.data
        smr, axis = _smr_frames(self.cell, m, d, q)
        beam = _Beam(self.cell, m, d, smr)
        poses, pairs, dists = [], [], []
        for i, qi in enumerate(q):
            beam.place(i, qi)
            mujoco.mj_collision(m, d)
            if d.ncon:
                contact = d.contact
                pairs.append(contact.geom.copy())
                dists.append(contact.dist.copy())
                poses.append(np.full(d.ncon, i))
        return smr, axis, _joined(poses, (0,)).astype(int), _joined(pairs, (0, 2)).astype(int), \
            _joined(dists, (0,))

    def feasible(self, q: np.ndarray) -> np.ndarray:
        """C5-C7 hold, shape (N,): C7 from the first pass, then no contact in the second."""
        m, d = self.verdict_model, self.verdict_data
        smr, axis = _smr_frames(self.cell, m, d, q)
        _, _, acceptance_margin, elevation_margin = _acceptance(self.cell, smr, axis)
        ok = (acceptance_margin >= 0) & (elevation_margin >= 0)
        accepted = np.flatnonzero(ok)
        beam = _Beam(self.cell, m, d, smr[accepted], self.least_rbound_m)
        for k, i in enumerate(accepted):
            beam.place(k, q[i])
            mujoco.mj_collision(m, d)
            ok[i] = d.ncon == 0
        return ok


def _smr_frames(cell: CellModel, m: mujoco.MjModel, d: mujoco.MjData, q: np.ndarray):
    """The first pass: the SMR's centre (N, 3) [m] and opening axis (N, 3) at each pose."""
    qpos = d.qpos[: q.shape[1]]  # the robot's joints come first, in chain order
    smr_pos, smr_mat = d.site_xpos[cell.smr_site], d.site_xmat[cell.smr_site]
    smr = np.empty((len(q), 3))
    axis = np.empty((len(q), 3))
    for i, qi in enumerate(q):
        qpos[:] = qi
        mujoco.mj_kinematics(m, d)
        smr[i] = smr_pos
        axis[i] = smr_mat[2::3]  # the site's z axis: the third column of its rotation
    return smr, axis


class _Beam:
    """The second pass's placing of a pose: the robot by its kinematics, the beam's geom (pose,
    size, bounds) written directly, from its placement computed for the batch at once."""

    def __init__(self, cell: CellModel, m: mujoco.MjModel, d: mujoco.MjData, smr_m: np.ndarray,
                 least_rbound_m: float = 0.0) -> None:
        self.m, self.d = m, d
        self.qpos = d.qpos[: cell.robot.n_joints]
        geom = cell.beam_geom
        self.size, self.rbound = m.geom_size[geom], m.geom_rbound[geom : geom + 1]
        self.aabb, self.pos, self.mat = m.geom_aabb[geom], d.geom_xpos[geom], d.geom_xmat[geom]
        self.centre, self.rotation, self.half = _beam_placement(cell, smr_m)
        self.extent = self.half + self.size[0]
        self.bound = np.maximum(self.extent, least_rbound_m)

    def place(self, i: int, qi: np.ndarray) -> None:
        self.qpos[:] = qi
        mujoco.mj_kinematics(self.m, self.d)
        self.size[1] = self.half[i]
        self.rbound[0], self.aabb[5] = self.bound[i], self.extent[i]
        self.pos[:] = self.centre[i]
        self.mat[:] = self.rotation[i]


def _joined(parts: list, shape: tuple) -> np.ndarray:
    return np.concatenate(parts) if parts else np.empty(shape)


def _beam_placement(cell: CellModel, smr_m: np.ndarray):
    """The beam capsule's centre (N, 3) [m], rotation (N, 9) (z along the beam) and half-length
    (N,) [m]: from the tracker head to ``beam_standoff_mm`` short of the SMR."""
    beam = smr_m - cell.head_m
    length = np.linalg.norm(beam, axis=1)
    # an SMR at the pivot itself (the tool inside the head, which C5 refuses) gets a vertical beam
    u = np.where(length[:, None] > _TINY_M, beam / np.maximum(length, _TINY_M)[:, None], [0, 0, 1.0])
    half = np.maximum((length - cell.cell.beam_standoff_mm / MM_PER_M) / 2, _TINY_M)
    helper = np.where(np.abs(u[:, :1]) < 0.9, [[1.0, 0.0, 0.0]], [[0.0, 1.0, 0.0]])
    x = np.cross(helper, u)
    x /= np.linalg.norm(x, axis=1)[:, None]
    rotation = np.stack([x, np.cross(u, x), u], axis=2).reshape(-1, 9)
    return cell.head_m + u * half[:, None], rotation, half


def _verdicts(cell: CellModel, parts, offsets: np.ndarray, n: int) -> CellCheck:
    """The per-pose margins from the workers' SMR frames and contacts."""
    smr = np.concatenate([p[0] for p in parts])
    axis = np.concatenate([p[1] for p in parts])
    pose = np.concatenate([p[2] + offsets[k] for k, p in enumerate(parts)])
    pairs = np.concatenate([p[3] for p in parts])
    dist_mm = np.concatenate([p[4] for p in parts]) * MM_PER_M
    beam = (pairs == cell.beam_geom).any(axis=1)
    c5, c5_pair = _least(pose[~beam], dist_mm[~beam] - cell.cell.clearance_mm, pairs[~beam], n)
    others = np.where(pairs[beam, 0] == cell.beam_geom, pairs[beam, 1], pairs[beam, 0])
    c6, c6_geom = _least(pose[beam], dist_mm[beam], others[:, None], n)
    incidence, elevation, acceptance_margin, elevation_margin = _acceptance(cell, smr, axis)
    tracker = cell.tracker
    return CellCheck(c5, c5_pair, c6, c6_geom[:, 0], incidence, acceptance_margin, elevation,
                     elevation_margin, cell.labels, cell.cell.clearance_mm,
                     cell.cell.beam_clearance_mm, tracker.acceptance_half_angle_deg,
                     tracker.elevation_range_deg)


def _acceptance(cell: CellModel, smr: np.ndarray, axis: np.ndarray):
    """C7 at the SMR's centres (N, 3) [m] and opening axes (N, 3): the incidence, the elevation
    and their margins, each (N,) in [deg] (the elevation's inf where the tracker has no range)."""
    to_head = cell.head_m - smr
    to_head /= np.linalg.norm(to_head, axis=1)[:, None]
    incidence = np.rad2deg(np.arccos(np.clip(np.einsum("ij,ij->i", to_head, axis), -1.0, 1.0)))
    tracker = cell.tracker
    up = -to_head @ tracker.rotation[:, 2]  # the beam (head to SMR) on the tracker's z axis
    elevation = np.rad2deg(np.arcsin(np.clip(up, -1.0, 1.0)))
    if tracker.elevation_range_deg is None:
        elevation_margin = np.full(len(smr), np.inf)
    else:
        low, high = tracker.elevation_range_deg
        elevation_margin = np.minimum(elevation - low, high - elevation)
    return incidence, elevation, tracker.acceptance_half_angle_deg - incidence, elevation_margin


def _least(pose: np.ndarray, value: np.ndarray, what: np.ndarray, n: int):
    """Per pose, the least ``value`` (capped at the report range) and its row of ``what``."""
    margin = np.full(n, REPORT_RANGE_MM)
    which = np.full((n, what.shape[1]), -1)
    order = np.lexsort((value, pose))
    first = order[np.unique(pose[order], return_index=True)[1]]
    keep = value[first] < REPORT_RANGE_MM
    margin[pose[first[keep]]] = value[first[keep]]
    which[pose[first[keep]]] = what[first[keep]]
    return margin, which
