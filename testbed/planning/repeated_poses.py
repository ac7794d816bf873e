"""Poses a plan holds twice: the rule that a planner's plan holds every pose once.

A pose is its commanded joint angles, rounded to the controller's resolution
(:meth:`~testbed.robot.robot_model.RobotModel.round_to_controller`): two poses are the same when a
controller would take the same angles for both, whatever their loads. A planner's plan holds each
pose once; a pose measured k times is asked for by repetition (the ``repetition`` planner, the
campaign's ``[plan] repeat``), which repeats a plan of distinct poses.
"""

from __future__ import annotations

import numpy as np


def repeated_poses(q_rad: np.ndarray) -> np.ndarray:
    """Shape (..., m): whether each pose of plans (..., m, n) equals an earlier pose of its plan
    (exactly: the poses are rounded ones, so the same angles are the same numbers)."""
    same = _same(q_rad)
    earlier = np.tril(np.ones(same.shape[-2:], dtype=bool), k=-1)  # row i, columns j < i
    return np.any(same & earlier, axis=-1)


def shared_poses(q_rad: np.ndarray) -> np.ndarray:
    """Shape (..., m): whether each pose of plans (..., m, n) equals another pose of its plan."""
    same = _same(q_rad)
    return np.any(same & ~np.eye(same.shape[-1], dtype=bool), axis=-1)


def distinct_plans(q_rad: np.ndarray) -> np.ndarray:
    """Shape (...): whether each plan (..., m, n) holds every pose once."""
    return ~np.any(repeated_poses(q_rad), axis=-1)


def _same(q_rad: np.ndarray) -> np.ndarray:
    """Shape (..., m, m): whether poses i and j of each plan are the same."""
    q = np.asarray(q_rad)
    return np.all(q[..., :, None, :] == q[..., None, :, :], axis=-1)
