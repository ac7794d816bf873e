"""Snapshots of calibration experiments: each pose rendered offscreen from MuJoCo.

Every image shows the robot's scene (:mod:`testbed.rendering.scene`) at the commanded configuration
of the NOMINAL model — snapshots illustrate poses, they measure nothing — with a translucent green
sphere where the SMR is at the test pose and, for a loaded experiment, a red arrow from the SMR
along the force, each sized to the robot's reach. The images and their contact sheet are written by
:mod:`testbed.rendering.images`. Without a working offscreen back-end (see ``render_backend``)
the functions warn once and return no images, so a campaign carries on.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import mujoco
import numpy as np

from testbed.errors import InputError
from testbed.pose_set import PoseSet
from testbed.rendering.gl_backend import gl_context
from testbed.rendering.images import label, write_png
from testbed.rendering.scene import Sizes, scene_spec
from testbed.robot.robot_model import KR270_MJCF, KR270_SCENE, SMR_SITE, RobotModel, load_robot
from testbed.scenario import TEST_POSE_DEG

MARKER_RGBA = (0.1, 0.85, 0.2, 0.45)
ARROW_RGBA = (0.9, 0.1, 0.1, 1.0)
SMR_HALO_RGBA = (1.0, 0.95, 0.2, 0.5)


@dataclass(frozen=True)
class View:
    """How a snapshot is framed by MuJoCo's free camera.

    Attributes:
        azimuth_deg: Camera azimuth about the vertical, in [deg].
        elevation_deg: Camera elevation (negative looks down), in [deg].
        margin: Framed radius as a multiple of the scene's radius about its centre.
    """

    azimuth_deg: float = -125.0
    elevation_deg: float = -15.0
    margin: float = 0.72


class SnapshotRenderer:
    """Offscreen renderer of a robot's scene; one GL context, reused for every image.

    Use as a context manager; ``available`` is False (and images are None) when no offscreen
    back-end works.

    Args:
        width: Image width in [px].
        height: Image height in [px].
        robot: The robot; its scene is :func:`scene_spec`'s.
        view: The camera angles and margin.
        scene_path: A scene file to draw instead of the robot's (the robot still sets the sizes).
        spec: A scene to draw instead of the robot's, its joints first in ``qpos`` (a work cell).
    """

    def __init__(self, width: int, height: int, robot: RobotModel, view: View = View(),
                 scene_path: Path | None = None, spec: mujoco.MjSpec | None = None):
        if width < 16 or height < 16:
            raise InputError(f"image size {width} x {height} px is too small; use at least 16 x 16")
        if spec is None:
            spec = scene_spec(robot) if scene_path is None else mujoco.MjSpec.from_file(str(scene_path))
        self.sizes = Sizes.of(robot)
        spec.visual.global_.offwidth = max(width, spec.visual.global_.offwidth)
        spec.visual.global_.offheight = max(height, spec.visual.global_.offheight)
        self.model = spec.compile()
        self.data = mujoco.MjData(self.model)
        self.width, self.height, self.view = width, height, view
        self._smr = self.model.site(SMR_SITE).id
        self._context = None
        self._mjr = None
        self._scene = mujoco.MjvScene(self.model, maxgeom=2000)

    def __enter__(self) -> SnapshotRenderer:
        self._context = gl_context(self.model.vis.global_.offwidth,
                                   self.model.vis.global_.offheight)
        if self._context is not None:
            self._mjr = mujoco.MjrContext(self.model, mujoco.mjtFontScale.mjFONTSCALE_150)
            mujoco.mjr_setBuffer(mujoco.mjtFramebuffer.mjFB_OFFSCREEN, self._mjr)
        return self

    def __exit__(self, *exc) -> None:
        if self._context is not None:
            self._context.make_current()
            self._mjr.free()
            self._context.free()
        self._context = self._mjr = None

    @property
    def available(self) -> bool:
        return self._context is not None

    def smr_position_m(self, q_rad: np.ndarray) -> np.ndarray:
        """SMR centre of the nominal model at ``q_rad`` (n,), base frame, shape (3,), in [m]."""
        self.data.qpos[: len(q_rad)] = q_rad
        mujoco.mj_kinematics(self.model, self.data)
        return self.data.site_xpos[self._smr].copy()

    def render(self, q_rad: np.ndarray, force_N: np.ndarray | None = None,
               marker_m: np.ndarray | None = None, geomgroups: tuple[int, ...] | None = None,
               smr_halo: bool = True) -> np.ndarray | None:
        """One RGB image of the robot at ``q_rad``.

        Args:
            q_rad: Joint values, shape (n,), in [rad] ([m] for a slide).
            force_N: Force on the SMR, base frame, shape (3,), in [N]; drawn as an arrow if nonzero.
            marker_m: Centre of the test-pose marker, shape (3,), in [m]; None draws none.
            geomgroups: Geom groups to draw (default MuJoCo's 0-2: the floor, the robot's visual
                geoms and the SMR, not the collision geoms of group 3); (0,) hides the robot.
            smr_halo: Whether to ring the SMR with a translucent halo so that it shows.

        Returns:
            Shape (height, width, 3) uint8 RGB, or None if no offscreen back-end works.
        """
        if not self.available:
            return None
        smr = self.smr_position_m(q_rad)
        self._update_scene(q_rad, self._camera(smr, marker_m, force_N), geomgroups)
        self._add_overlays(smr, force_N, marker_m, smr_halo and (geomgroups is None or 2 in geomgroups))
        return self._pixels()

    def _update_scene(self, q_rad, camera: mujoco.MjvCamera,
                      geomgroups: tuple[int, ...] | None) -> None:
        """Pose the model and fill the scene as ``camera`` sees it, before any overlay."""
        self._context.make_current()  # another renderer may have taken the thread's context
        self.data.qpos[: len(q_rad)] = q_rad
        mujoco.mj_forward(self.model, self.data)
        option = mujoco.MjvOption()  # groups 0-2 shown: the floor, the robot, the SMR site
        if geomgroups is not None:
            option.geomgroup[:] = [int(g in geomgroups) for g in range(len(option.geomgroup))]
            option.sitegroup[:] = option.geomgroup
        # One update leaves the shadows fitted to the previous update's camera (the first image
        # after a pose change differed from the next); a second makes each image its pose's alone.
        for _ in range(2):
            mujoco.mjv_updateScene(self.model, self.data, option, None, camera,
                                   mujoco.mjtCatBit.mjCAT_ALL, self._scene)

    def _add_overlays(self, smr_m, force_N, marker_m, smr_halo: bool) -> None:
        """The test-pose marker, the SMR's halo and the load arrow (see :meth:`render`)."""
        if marker_m is not None:
            self._add_sphere(marker_m, self.sizes.marker_radius_m, MARKER_RGBA)
        if smr_halo:
            self._add_sphere(smr_m, self.sizes.smr_halo_radius_m, SMR_HALO_RGBA)
        if force_N is not None and np.linalg.norm(force_N) > 0:
            self._add_arrow(smr_m, smr_m + np.asarray(force_N, dtype=float) * self.sizes.arrow_m_per_N)

    def _pixels(self) -> np.ndarray:
        """The scene with its overlays rendered, shape (height, width, 3) uint8 RGB, top row first."""
        viewport = mujoco.MjrRect(0, 0, self.width, self.height)
        mujoco.mjr_render(viewport, self._scene, self._mjr)
        rgb = np.empty((self.height, self.width, 3), dtype=np.uint8)
        mujoco.mjr_readPixels(rgb, None, viewport, self._mjr)
        return np.flipud(rgb).copy()

    def _camera(self, smr_m, marker_m, force_N) -> mujoco.MjvCamera:
        """A free camera that frames the whole arm, the marker and the arrow from a fixed angle."""
        points = [self.data.xpos[1:], smr_m[None]]
        if marker_m is not None:
            points.append(np.asarray(marker_m)[None])
        if force_N is not None:
            points.append(smr_m[None] + np.asarray(force_N)[None] * self.sizes.arrow_m_per_N)
        points = np.concatenate(points)
        margin = self.sizes.frame_margin_m
        lo, hi = points.min(axis=0) - margin, points.max(axis=0) + margin
        lo[2] = 0.0
        centre = 0.5 * (lo + hi)
        radius = 0.5 * np.linalg.norm(hi - lo) * self.view.margin
        half_fov = np.deg2rad(self.model.vis.global_.fovy) / 2
        aspect = min(1.0, self.width / self.height)
        camera = mujoco.MjvCamera()
        camera.type = mujoco.mjtCamera.mjCAMERA_FREE
        camera.lookat[:] = centre
        camera.distance = radius / np.sin(np.arctan(np.tan(half_fov) * aspect))
        camera.azimuth = self.view.azimuth_deg
        camera.elevation = self.view.elevation_deg
        return camera

    def _next_geom(self) -> mujoco.MjvGeom:
        if self._scene.ngeom >= self._scene.maxgeom:
            raise RuntimeError("the render scene has no room for the overlay geoms")
        self._scene.ngeom += 1
        return self._scene.geoms[self._scene.ngeom - 1]

    def _add_sphere(self, centre_m, radius_m: float, rgba) -> None:
        mujoco.mjv_initGeom(self._next_geom(), mujoco.mjtGeom.mjGEOM_SPHERE,
                            np.full(3, radius_m), np.asarray(centre_m, dtype=float),
                            np.eye(3).ravel(), np.asarray(rgba, dtype=np.float32))

    def _add_arrow(self, start_m, end_m) -> None:
        geom = self._next_geom()
        mujoco.mjv_initGeom(geom, mujoco.mjtGeom.mjGEOM_ARROW, np.zeros(3), np.zeros(3),
                            np.eye(3).ravel(), np.asarray(ARROW_RGBA, dtype=np.float32))
        mujoco.mjv_connector(geom, mujoco.mjtGeom.mjGEOM_ARROW, self.sizes.arrow_width_m,
                             np.asarray(start_m, dtype=float), np.asarray(end_m, dtype=float))


def render_experiments(experiments: PoseSet, out_dir: str | Path,
                       test_pose_q_rad: np.ndarray | None = None, width: int = 640,
                       height: int = 480, show_test_marker: bool = True, *,
                       robot: RobotModel, shown_width_px: float | None = None) -> list[Path]:
    """Render each experiment's pose to ``out_dir/pose_01.png`` … and return the paths.

    Args:
        experiments: The poses (and loads) to draw.
        out_dir: Folder for the images (created if missing).
        test_pose_q_rad: Test pose whose SMR position is marked, shape (n,), in [rad]; default the
            named scenarios' on the robot (its file's ``test`` keyframe, else their q0).
        width: Image width in [px].
        height: Image height in [px].
        show_test_marker: Whether to draw the test-pose marker.
        robot: The robot, drawn in its scene (:func:`scene_spec`).
        shown_width_px: The width an image is shown at, in [px] (a contact sheet's tile in the
            report), to which its label is sized; default its own width.

    Returns:
        The written PNG files in experiment order; empty if no offscreen back-end works.
    """
    if test_pose_q_rad is not None:
        q0 = np.asarray(test_pose_q_rad)
    else:
        q0 = robot.test_q_rad if robot.test_q_rad is not None else np.deg2rad(TEST_POSE_DEG)
    if q0.shape != (robot.n_joints,):
        raise InputError(f"the test pose of {robot.mjcf_path.name} needs {robot.n_joints} joint "
                         f"values, got shape {q0.shape}")
    out_dir = Path(out_dir)
    digits = max(2, len(str(len(experiments))))
    paths = []
    with SnapshotRenderer(width, height, robot) as renderer:
        if not renderer.available:
            return []
        marker = renderer.smr_position_m(q0) if show_test_marker else None
        for i, (q, force, moment) in enumerate(zip(experiments.q_rad, experiments.wrench.force_N,
                                                   experiments.wrench.moment_Nm, strict=True)):
            rgb = renderer.render(q, force, marker)
            label(rgb, f"pose {i + 1}", robot.to_table_units(robot.to_controller(q)), force, moment,
                  "deg, mm" if robot.prismatic.any() else "deg", shown_width_px)
            path = out_dir / f"pose_{i + 1:0{digits}d}.png"
            write_png(path, rgb)
            paths.append(path)
    return paths


def _render_model_png(path: str | Path, width: int = 1024, height: int = 768,
                     scene_path: Path = KR270_SCENE) -> Path | None:
    """The model's picture (menagerie's ``<model>.png``): the scene at the ``home`` keyframe.

    Returns:
        ``path``, or None if no offscreen back-end works.
    """
    with SnapshotRenderer(width, height, load_robot(KR270_MJCF),
                          View(azimuth_deg=-120.0, elevation_deg=-15.0, margin=0.8),
                          scene_path=scene_path) as renderer:
        if not renderer.available:
            return None
        home = renderer.model.keyframe("home").qpos
        rgb = renderer.render(home, smr_halo=False)
    write_png(Path(path), rgb)
    return Path(path)
