"""Snapshots in the work cell: the cell, the tracker, its beam and the constraints' verdicts.

The scene is the cell's own (:func:`testbed.cell.scene.build_spec`: the geometry the checks use,
geom for geom) with the floor and lights of :func:`~testbed.rendering.scene.add_floor_and_lights`.
The verdicts are :class:`~testbed.cell.CellChecker`'s, shown and never re-derived:

- the beam, from the tracker head to the SMR: green where C6 (line of sight) and C7 (the SMR's
  acceptance, the tracker's elevation range) hold, red where either fails;
- the geoms a failing constraint names, tinted red: C5's nearest pair, C6's blocker. The robot's
  are its collision geoms (what the checks measure), drawn over its visual meshes;
- each constraint's margin, green or red, in a band at the bottom.

The tracker's view is a camera at the beam's pivot looking at the SMR, with a cross-hair round
the SMR in the beam's colour: whatever stands between the tracker and the SMR covers the
cross-hair's centre. (The camera sits inside the tracker's head, whose faces, all turned away
from it, MuJoCo does not draw; the tripod below stays, an obstacle the beam can meet.)
"""

from __future__ import annotations

import contextlib
from pathlib import Path

import cv2
import mujoco
import numpy as np

from testbed.cell import REPORT_RANGE_MM, CellCheck, CellChecker, CellModel
from testbed.cell.scene import PREFIX, build_spec
from testbed.pose_set import PoseSet
from testbed.rendering.images import header, label, verdict_band, write_png
from testbed.rendering.scene import FLOOR, add_floor_and_lights
from testbed.rendering.snapshots import SnapshotRenderer, View
from testbed.scenario.scaling import reach_ratio

SEEN_RGBA = (0.1, 0.9, 0.2, 1.0)
BLOCKED_RGBA = (0.95, 0.05, 0.05, 1.0)
TINT_RGBA = (1.0, 0.05, 0.05, 0.55)
VISUAL_GROUP = 2  # menagerie's visual meshes' group, drawn by default
_BEAM_WIDTH_PX = 3  # at the centre of the view: a line at any image size, not a pipe
# on the KR 270 in [m], scaled by the robot's reach like the other overlays' sizes
_TRACKER_VIEW_HALF_HEIGHT_M = 0.8  # the tracker's view at the SMR: the tool, the wrist, the forearm
_CELL_VIEW = View(elevation_deg=-22.0)  # from a little higher than a robot alone: the layout shows
_CROSS_HAIR_GAP = 0.04  # of the image height: the centre stays the scene's


class CellSnapshotRenderer(SnapshotRenderer):
    """Offscreen renderer of a robot in its work cell (see the module); a context manager.

    Args:
        cell: The compiled cell the verdicts come from.
        width: Image width in [px].
        height: Image height in [px].
        view: The overview's camera angles and margin.
    """

    def __init__(self, cell: CellModel, width: int = 640, height: int = 480, view: View = _CELL_VIEW):
        super().__init__(width, height, cell.robot, view, spec=_cell_scene_spec(cell))
        if self.model.ngeom != cell.model.ngeom:  # the verdicts name geoms by the checks' ids
            raise RuntimeError("the cell's picture does not hold the checks' geoms, one for one")
        self.cell = cell

    def overview(self, q_rad, check: CellCheck, i: int, force_N=None, marker_m=None) -> np.ndarray | None:
        """Pose ``i`` of ``check`` at ``q_rad`` (n,) [rad] in the cell, with its beam.

        Args:
            q_rad: Joint values, shape (n,), in [rad] ([m] for a slide).
            check: The verdicts of the poses; ``i`` is this pose's row.
            i: The pose's row in ``check``, from 0.
            force_N: Force on the SMR, base frame, shape (3,), in [N]; drawn as an arrow if nonzero.
            marker_m: Centre of the test-pose marker, shape (3,), in [m]; None draws none.

        Returns:
            Shape (height, width, 3) uint8 RGB, or None if no offscreen back-end works.
        """
        if not self.available:
            return None
        smr = self.smr_position_m(q_rad)
        camera = self._camera(smr, marker_m, force_N)
        with self._tinted(_named_geoms(check, i)):
            self._update_scene(q_rad, camera, None)
        self._add_overlays(smr, force_N, marker_m, smr_halo=True)
        geom = self._next_geom()
        rgba = np.asarray(_beam_rgba(check, i), dtype=np.float32)
        mujoco.mjv_initGeom(geom, mujoco.mjtGeom.mjGEOM_CAPSULE, np.zeros(3), np.zeros(3),
                            np.eye(3).ravel(), rgba)
        mujoco.mjv_connector(geom, mujoco.mjtGeom.mjGEOM_CAPSULE,
                             _BEAM_WIDTH_PX / 2 * self._pixel_m(camera.distance),
                             self.cell.head_m, smr)
        geom.emission = 0.8  # the beam's colour, whatever the light
        return self._pixels()

    def tracker_view(self, q_rad, check: CellCheck, i: int) -> np.ndarray | None:
        """What the tracker head sees of pose ``i`` at ``q_rad`` (n,) [rad]: the SMR at the centre.

        Returns:
            Shape (height, width, 3) uint8 RGB, or None if no offscreen back-end works.
        """
        if not self.available:
            return None
        smr = self.smr_position_m(q_rad)
        beam = smr - self.cell.head_m
        range_m = max(float(np.linalg.norm(beam)), 1e-6)
        camera = mujoco.MjvCamera()
        camera.type = mujoco.mjtCamera.mjCAMERA_FREE
        camera.lookat[:] = smr
        camera.distance = range_m
        camera.azimuth = np.rad2deg(np.arctan2(beam[1], beam[0]))
        camera.elevation = np.rad2deg(np.arcsin(np.clip(beam[2] / range_m, -1.0, 1.0)))
        half_height_m = _TRACKER_VIEW_HALF_HEIGHT_M * reach_ratio(self.cell.robot)
        fovy = self.model.vis.global_.fovy
        self.model.vis.global_.fovy = 2 * np.rad2deg(np.arctan(half_height_m / range_m))
        try:
            with self._tinted(_named_geoms(check, i)):
                self._update_scene(q_rad, camera, None)
        finally:
            self.model.vis.global_.fovy = fovy
        rgb = self._pixels()
        _cross_hair(rgb, _beam_rgba(check, i))
        return rgb

    def _pixel_m(self, distance_m: float) -> float:
        """The height of a pixel at ``distance_m`` [m] from the camera, in [m]."""
        return 2 * distance_m * np.tan(np.deg2rad(self.model.vis.global_.fovy) / 2) / self.height

    @contextlib.contextmanager
    def _tinted(self, geoms: np.ndarray):
        """Draw ``geoms`` red (a robot's collision geom among its visual meshes) while inside."""
        m = self.model
        saved = m.geom_group[geoms].copy(), m.geom_rgba[geoms].copy(), m.geom_matid[geoms].copy()
        m.geom_group[geoms] = VISUAL_GROUP
        m.geom_rgba[geoms] = TINT_RGBA
        m.geom_matid[geoms] = -1  # a material's colour would hide the tint
        try:
            yield
        finally:
            m.geom_group[geoms], m.geom_rgba[geoms], m.geom_matid[geoms] = saved


def _cell_scene_spec(cell: CellModel) -> mujoco.MjSpec:
    """The cell's scene to draw: the checks' geometry, the checker floor, lights and a sky."""
    spec = build_spec(cell.robot, cell.cell, cell.tracker)[0]
    add_floor_and_lights(spec, cell.robot)
    if cell.cell.floor:
        floor = spec.geom(f"{PREFIX}floor")
        floor.material, floor.rgba = FLOOR, [1, 1, 1, 1]
    # menagerie's scenes' sky, its haze at the horizon (where the floor's edges would alias into a
    # white line) and headlight (MuJoCo's default leaves the cell dim)
    spec.add_texture(type=mujoco.mjtTexture.mjTEXTURE_SKYBOX, builtin=mujoco.mjtBuiltin.mjBUILTIN_GRADIENT,
                     rgb1=[0.3, 0.5, 0.7], rgb2=[0.0, 0.0, 0.0], width=512, height=3072)
    spec.visual.rgba.haze = [0.15, 0.25, 0.35, 1.0]
    headlight = spec.visual.headlight
    headlight.ambient, headlight.diffuse, headlight.specular = [0.3] * 3, [0.6] * 3, [0.0] * 3
    return spec


def _named_geoms(check: CellCheck, i: int) -> np.ndarray:
    """The geoms pose ``i``'s failing constraints name: C5's pair and C6's blocker, ids."""
    named = []
    if not check.collision_free[i]:
        named += list(check.collision_pair[i])
    if not check.in_sight[i]:
        named.append(check.sight_blocker[i])
    return np.unique(np.array([g for g in named if g >= 0], dtype=int))


def _beam_rgba(check: CellCheck, i: int) -> tuple[float, float, float, float]:
    """Green where the tracker sees the SMR at pose ``i`` (C6 and C7 hold), else red."""
    return SEEN_RGBA if check.in_sight[i] and check.accepted[i] else BLOCKED_RGBA


def verdict_parts(check: CellCheck, i: int) -> list[tuple[str, bool]]:
    """Pose ``i``'s margins as the band shows them, with whether each holds."""
    def mm(margin: float) -> str:
        return f">= {REPORT_RANGE_MM:+.0f} mm" if margin >= REPORT_RANGE_MM else f"{margin:+.1f} mm"

    parts = [(f"C5 {mm(check.collision_margin_mm[i])}", bool(check.collision_free[i])),
             (f"C6 {mm(check.sight_margin_mm[i])}", bool(check.in_sight[i])),
             (f"C7 {check.acceptance_margin_deg[i]:+.1f} deg", bool(check.acceptance_margin_deg[i] >= 0))]
    if check.elevation_range_deg is not None:
        parts.append((f"elev. {check.elevation_margin_deg[i]:+.1f} deg",
                      bool(check.elevation_margin_deg[i] >= 0)))
    return parts


def _cross_hair(rgb: np.ndarray, rgba) -> None:
    """Four strokes round the image's centre, in place, its centre left as it is."""
    height, width = rgb.shape[:2]
    cx, cy = width // 2, height // 2
    gap, arm = max(2, int(_CROSS_HAIR_GAP * height)), int(0.12 * height)
    colour = tuple(int(255 * c) for c in rgba[:3])
    stroke = max(1, height // 240)
    for dx, dy in ((1, 0), (-1, 0), (0, 1), (0, -1)):
        ends = (cx + dx * gap, cy + dy * gap), (cx + dx * arm, cy + dy * arm)
        cv2.line(rgb, *ends, (0, 0, 0), 3 * stroke, cv2.LINE_AA)  # an outline: it shows on red
        cv2.line(rgb, *ends, colour, stroke, cv2.LINE_AA)


def render_cell_experiments(experiments: PoseSet, out_dir: Path, cell: CellModel,
                            test_pose_q_rad: np.ndarray | None, width: int, height: int,
                            shown_width_px: float | None = None) -> tuple[list[Path], list[Path]]:
    """Each pose in the cell (``pose_01.png`` …) and the tracker's view of it (``tracker_01.png`` …).

    Args:
        experiments: The poses (and loads) to draw.
        out_dir: Folder for the images (created if missing).
        cell: The robot's cell; the poses are checked against it here.
        test_pose_q_rad: Test pose whose SMR position is marked, shape (n,), in [rad]; None for none.
        width: Image width in [px].
        height: Image height in [px].
        shown_width_px: The width an image is shown at, in [px] (a contact sheet's tile in the
            report), to which its labels are sized; default its own width.

    Returns:
        The overviews and the tracker's views, in experiment order; empty if no offscreen back-end
        works.
    """
    with CellChecker(cell) as checker:
        check = checker.check(experiments.q_rad)
    robot = cell.robot
    unit = "deg, mm" if robot.prismatic.any() else "deg"
    digits = max(2, len(str(len(experiments))))
    overviews, views = [], []
    with CellSnapshotRenderer(cell, width, height) as renderer:
        if not renderer.available:
            return [], []
        marker = None if test_pose_q_rad is None else renderer.smr_position_m(test_pose_q_rad)
        for i, (q, force, moment) in enumerate(zip(experiments.q_rad, experiments.wrench.force_N,
                                                   experiments.wrench.moment_Nm, strict=True)):
            rgb = renderer.overview(q, check, i, force, marker)
            label(rgb, f"pose {i + 1}", robot.to_table_units(robot.to_controller(q)), force, moment,
                  unit, shown_width_px)
            verdict_band(rgb, verdict_parts(check, i), shown_width_px)
            overviews.append(Path(out_dir) / f"pose_{i + 1:0{digits}d}.png")
            write_png(overviews[-1], rgb)
            rgb = renderer.tracker_view(q, check, i)
            range_m = np.linalg.norm(renderer.smr_position_m(q) - cell.head_m)
            header(rgb, [f"pose {i + 1}: the tracker's view, range {range_m:.2f} m, incidence "
                        f"{check.incidence_deg[i]:.1f} deg"], shown_width_px)
            verdict_band(rgb, verdict_parts(check, i), shown_width_px)
            views.append(Path(out_dir) / f"tracker_{i + 1:0{digits}d}.png")
            write_png(views[-1], rgb)
    return overviews, views
