"""An independent reference for the robot's collision model: MuJoCo's pairwise distances on the
robot's own ``scene.xml``, the pairs written out here from the body tree.

Nothing of :mod:`testbed.cell` is used: the scene is the asset folder's own (its ``floor`` geom,
the robot's boxes as MuJoCo compiles them), every pair is measured with ``mj_geomDistance`` one by
one, and the pairs checked are chosen here: two bodies of different welds that are not parent and
child (welds counted as one body), not excluded by the file's ``<contact>`` section; each robot
geom against the floor, but the base's (welded to the world).
"""

from __future__ import annotations

import mujoco
import numpy as np

MM_PER_M = 1000.0


class ReferenceDistances:
    """The least distance [mm] of a robot's checked pairs at poses, one ``mj_geomDistance`` each."""

    def __init__(self, scene_xml) -> None:
        self.model = mujoco.MjModel.from_xml_path(str(scene_xml))
        self.data = mujoco.MjData(self.model)
        m = self.model
        weld = m.body_weldid
        excluded = {frozenset((weld[s >> 16], weld[s & 0xFFFF])) for s in m.exclude_signature}
        floor = m.geom("floor").id
        colliding = [g for g in range(m.ngeom) if (m.geom_contype[g] or m.geom_conaffinity[g])
                     and g != floor]
        self.link_pairs, self.floor_pairs = [], []
        for i, a in enumerate(colliding):
            body_a = weld[m.geom_bodyid[a]]
            if body_a != 0:
                self.floor_pairs.append((floor, a))
            for b in colliding[i + 1:]:
                body_b = weld[m.geom_bodyid[b]]
                adjacent = weld[m.body_parentid[body_a]] == body_b or \
                    weld[m.body_parentid[body_b]] == body_a
                if body_a != body_b and not adjacent and frozenset((body_a, body_b)) not in excluded:
                    self.link_pairs.append((a, b))

    def least_mm(self, q_rad: np.ndarray, pairs=None, reach_m: float = 0.5) -> np.ndarray:
        """The least distance of ``pairs`` (default: the links' and the floor's) at each
        configuration (N, n), shape (N,), in [mm]; ``reach_m`` in [m] caps what is measured."""
        pairs = self.link_pairs + self.floor_pairs if pairs is None else pairs
        m, d = self.model, self.data
        out = np.empty(len(q_rad))
        for i, q in enumerate(np.atleast_2d(q_rad)):
            d.qpos[: len(q)] = q
            mujoco.mj_kinematics(m, d)
            out[i] = min(mujoco.mj_geomDistance(m, d, a, b, reach_m, None) for a, b in pairs)
        return out * MM_PER_M

    def body_pair(self, name_1: str, name_2: str, group: int) -> list[tuple[int, int]]:
        """Every pair of geoms of ``group`` (3 collision, 2 visual) between two bodies (a body's
        welded children included)."""
        m = self.model
        weld = m.body_weldid

        def geoms(name):
            body = weld[m.body(name).id]
            return [g for g in range(m.ngeom) if weld[m.geom_bodyid[g]] == body
                    and m.geom_group[g] == group]
        return [(a, b) for a in geoms(name_1) for b in geoms(name_2)]
