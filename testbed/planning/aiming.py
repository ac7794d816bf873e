"""Random poses that face the right way: a wrist joint drawn where its cone constraint can hold.

Two constraints of a cell are cones on a direction the wrist turns: C7 wants the SMR's opening
axis within the acceptance half-angle of the beam to the tracker (docs/cell.md), and C3 wants a
loaded pose's tool axis within ``max_tool_tilt_deg`` of the downward vertical. A 30° cone is 7 % of
the sphere, so of uniform draws about 7 % keep C7, and about 0.5 % keep both. A joint turns a
direction v downstream of it about its axis ω: with v at zero turn v₀ = v_∥ + v_⊥,

    v(θ)·d = v_∥·d + ρ cos(θ − ψ) ≥ cos(half-angle),

ρ and ψ the length and angle of the target d's components along v_⊥ and ω × v_⊥, so the window
of θ where the cone holds follows in closed form. :func:`_aim_joint` redraws a joint uniformly in
its window (at a uniformly chosen turn of it within the joint limits), the other joints staying
as drawn. Loaded poses aim the second-last joint at C3's cone, then every pose aims the last at
C7's. Other joints move the point and the directions a little (the SMR's offset from the axis over
a range of metres: a degree or two), so the windows are approximate and every pose is still
checked; the draw is uniform in the other joints and conditionally uniform in each window.
"""

from __future__ import annotations

import numpy as np

from testbed.estimator.serial_chain import SerialChain
from testbed.estimator.vectors import cross

_DOWN = np.array([0.0, 0.0, -1.0])


def _aim_joint(chain: SerialChain, q_rad: np.ndarray, joint: int, direction, target,
              half_angle_rad: float, limits_rad, rng: np.random.Generator) -> np.ndarray:
    """``q_rad`` (N, n) with ``joint`` redrawn in the window where ``direction`` lies within the
    cone around ``target``; poses without a window (and slides) are returned unchanged.

    Args:
        direction: ``f(pose) -> (N, 3)`` unit vectors that the joint turns (tool axis, opening).
        target: ``f(pose) -> (N, 3)`` the cone's unit axes (down, the beam to the tracker).
        half_angle_rad: The cone's half-angle.
        limits_rad: The joint limits ``(lower (n,), upper (n,))``.
    """
    q = np.array(q_rad, dtype=float)
    if chain.prismatic[joint]:
        return q
    q[:, joint] = 0.0
    pose = chain.forward(q)
    omega = pose.axes[:, joint, :]
    v, d = direction(pose), target(pose)
    along = np.sum(v * omega, axis=-1, keepdims=True) * omega
    across = v - along
    c1, c2 = np.sum(d * across, -1), np.sum(d * cross(omega, across), -1)
    rho, psi = np.hypot(c1, c2), np.arctan2(c2, c1)
    kappa = (np.cos(half_angle_rad) - np.sum(d * along, -1)) / np.where(rho > 0, rho, 1.0)
    window = np.arccos(np.clip(kappa, -1.0, 1.0))  # half-width; π where every turn holds
    theta = psi + rng.uniform(-1.0, 1.0, len(q)) * window
    low, high = limits_rad[0][joint], limits_rad[1][joint]
    first = np.ceil((low - theta) / (2 * np.pi))
    turns = np.floor((high - theta) / (2 * np.pi)) - first + 1
    aimed = theta + 2 * np.pi * (first + np.floor(rng.random(len(q)) * np.maximum(turns, 1)))
    reachable = (rho > 0) & (kappa <= 1.0) & (turns >= 1)
    q[:, joint] = np.where(reachable, aimed, q_rad[:, joint])
    return q


def aim_wrist(chain: SerialChain, q_rad: np.ndarray, tracker, max_tool_tilt_deg: float | None,
              limits_rad, rng: np.random.Generator) -> np.ndarray:
    """Loaded poses (``max_tool_tilt_deg`` given): the second-last joint aimed at C3's cone; then
    the last joint aimed at C7's (the SMR facing the tracker)."""
    q = np.asarray(q_rad, dtype=float)
    n = chain.n_joints
    if max_tool_tilt_deg is not None and n >= 2:
        q = _aim_joint(chain, q, n - 2, lambda pose: pose.tool_rotation[..., :, 2],
                      lambda pose: np.broadcast_to(_DOWN, pose.tool_origin.shape),
                      np.deg2rad(max_tool_tilt_deg), limits_rad, rng)

    def beam(pose):
        to_head = tracker.head_mm - pose.point("smr")
        return to_head / np.linalg.norm(to_head, axis=-1, keepdims=True)

    return _aim_joint(chain, q, n - 1, lambda pose: pose.tool_rotation @ np.asarray(tracker.smr_axis),
                     beam, np.deg2rad(tracker.acceptance_half_angle_deg), limits_rad, rng)
