"""Offscreen snapshots: the robot, the load arrow and the test marker show; sheets tile; no GL is
survivable."""

from __future__ import annotations

import warnings

import cv2
import numpy as np
import pytest
from robot_files import ASSET_ARMS, write_test_arm

from testbed.cli import render as render_command
from testbed.errors import InputError
from testbed.pose_set import PoseSet
from testbed.rendering import gl_backend as render_backend
from testbed.rendering import scene
from testbed.rendering.images import contact_sheet, font
from testbed.rendering.scene import Sizes, scene_spec
from testbed.rendering.snapshots import SnapshotRenderer, render_experiments
from testbed.robot.robot_model import load_robot
from testbed.robot.wrench import Wrench

W, H = 160, 120
HOME = np.deg2rad([0.0, -90.0, 90.0, 0.0, 0.0, 0.0])
TEST_POSE = np.deg2rad([0.0, -45.0, 75.0, 0.0, 60.0, 0.0])
POSE = np.deg2rad([30.0, -60.0, 100.0, 45.0, -50.0, 90.0])


@pytest.fixture(scope="module")
def renderer(robot):
    if render_backend.offscreen_backend() is None:
        pytest.skip("no offscreen OpenGL back-end (EGL or OSMesa) works on this machine")
    with SnapshotRenderer(W, H, robot) as r:
        yield r


def _changed(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Mask of pixels that differ clearly (not just by anti-aliasing noise)."""
    return np.abs(a.astype(int) - b.astype(int)).max(axis=-1) > 30


def test_snapshot_is_not_blank_the_robot_covers_a_fair_share_of_the_image(renderer):
    with_robot = renderer.render(HOME)
    background = renderer.render(HOME, geomgroups=(0,))  # floor only: robot and SMR hidden
    assert with_robot.shape == (H, W, 3) and with_robot.dtype == np.uint8
    covered = _changed(with_robot, background).mean()
    assert 0.05 < covered < 0.6
    assert with_robot.std() > 10  # not one flat colour


def test_robot_pixels_are_the_model_orange(renderer):
    with_robot = renderer.render(HOME, smr_halo=False)
    robot = _changed(with_robot, renderer.render(HOME, geomgroups=(0,)))
    r, g, b = with_robot[robot].astype(float).mean(axis=0)
    assert r > g > b  # orange links dominate the changed pixels


def test_load_arrow_appears_as_red_pixels_only_for_a_loaded_experiment(renderer):
    unloaded = renderer.render(POSE)
    loaded = renderer.render(POSE, force_N=np.array([0.0, 0.0, -2650.0]))
    assert np.array_equal(unloaded, renderer.render(POSE, force_N=np.zeros(3)))
    arrow = _changed(loaded, unloaded)
    assert arrow.sum() > 20
    r, g, b = loaded[arrow].astype(float).mean(axis=0)
    assert r > 1.5 * g and r > 1.5 * b


def test_test_pose_marker_appears_green_where_the_test_pose_puts_the_smr(renderer):
    marker = renderer.smr_position_m(TEST_POSE)
    np.testing.assert_allclose(marker, [2.081903, 0.0, 0.362666], atol=1e-6)  # docs/robot.md
    plain = renderer.render(POSE)
    marked = renderer.render(POSE, marker_m=marker)
    changed = _changed(marked, plain)
    assert changed.sum() > 5
    # The marker is translucent: what it adds to the pixels behind it is green.
    r, g, b = (marked[changed].astype(float) - plain[changed]).mean(axis=0)
    assert g > r and g > b


def test_render_experiments_writes_one_labelled_png_per_pose(renderer, robot, tmp_path):
    experiments = PoseSet(np.stack([HOME, POSE]), Wrench.vertical([0.0, -1000.0]))
    paths = render_experiments(experiments, tmp_path, width=W, height=H, robot=robot)
    assert [p.name for p in paths] == ["pose_01.png", "pose_02.png"]
    images = [cv2.imread(str(p)) for p in paths]
    assert all(image.shape == (H, W, 3) for image in images)
    unlabelled = cv2.cvtColor(renderer.render(HOME, marker_m=renderer.smr_position_m(TEST_POSE)),
                              cv2.COLOR_RGB2BGR)
    # the label band on top, at most four lines on an image this narrow; the rest is the snapshot
    line_px = font(W)[2]
    band = slice(0, 4 * line_px + line_px // 2)
    assert np.array_equal(images[0][band.stop:], unlabelled[band.stop:])
    assert not np.array_equal(images[0][band], unlabelled[band])
    assert not list(tmp_path.glob(".*.tmp"))


def test_contact_sheet_tiles_images_row_by_row_and_pads_the_last_row(tmp_path):
    rng = np.random.default_rng(7)
    tiles = [rng.integers(0, 256, size=(30, 40, 3), dtype=np.uint8) for _ in range(5)]
    paths = []
    for i, tile in enumerate(tiles):
        paths.append(tmp_path / f"t{i}.png")
        cv2.imwrite(str(paths[-1]), tile)
    sheet = cv2.imread(str(contact_sheet(paths, tmp_path / "sheet.png", columns=2)))
    assert sheet.shape == (90, 80, 3)
    np.testing.assert_array_equal(sheet[30:60, 40:80], tiles[3])
    np.testing.assert_array_equal(sheet[60:90, 0:40], tiles[4])
    assert not sheet[60:90, 40:80].any()
    assert contact_sheet([], tmp_path / "none.png") is None


def test_render_command_writes_pose_images_and_the_contact_sheet(renderer, tmp_path, capsys):
    plan = tmp_path / "plan.csv"
    PoseSet(np.stack([HOME, TEST_POSE, POSE]),
                  Wrench.vertical([0.0, -1000.0, -2000.0])).to_frame().to_csv(plan, index=False)
    out = tmp_path / "render"
    code = render_command.main(["--plan", str(plan), "--out", str(out), "--width", str(W),
                                "--height", str(H), "--no-test-marker"])
    assert code == 0
    assert sorted(p.name for p in out.glob("pose_*.png")) == [f"pose_0{i}.png" for i in (1, 2, 3)]
    assert cv2.imread(str(out / "contact_sheet.png")).shape == (H, 3 * W, 3)
    assert "contact_sheet.png" in capsys.readouterr().out


def test_render_command_reports_a_missing_plan_with_exit_code_2(tmp_path, capsys):
    code = render_command.main(["--plan", str(tmp_path / "nope.csv"), "--out", str(tmp_path)])
    assert code == 2
    assert "nope.csv does not exist" in capsys.readouterr().err


def test_without_a_working_backend_rendering_warns_and_returns_no_images(monkeypatch, robot, tmp_path):
    monkeypatch.delenv("MUJOCO_GL", raising=False)
    monkeypatch.setattr(render_backend, "probe", lambda backend: f"no {backend} library")
    render_backend.offscreen_backend.cache_clear()
    try:
        with pytest.warns(render_backend.RenderingUnavailableWarning, match="libosmesa6") as caught:
            paths = render_experiments(PoseSet.unloaded(HOME[None]), tmp_path, robot=robot)
        assert "egl: no egl library; osmesa: no osmesa library" in str(caught[0].message)
        assert paths == [] and not list(tmp_path.iterdir())
        with warnings.catch_warnings():
            warnings.simplefilter("error")  # the choice is made once: no second warning
            assert render_backend.offscreen_backend() is None
    finally:
        render_backend.offscreen_backend.cache_clear()


def test_contact_sheet_refuses_images_of_different_sizes_and_zero_columns(tmp_path):
    small, large = tmp_path / "small.png", tmp_path / "large.png"
    cv2.imwrite(str(small), np.zeros((10, 10, 3), np.uint8))
    cv2.imwrite(str(large), np.zeros((20, 10, 3), np.uint8))
    with pytest.raises(InputError, match="differ in size"):
        contact_sheet([small, large], tmp_path / "sheet.png")
    with pytest.raises(InputError, match="at least 1 column"):
        contact_sheet([small], tmp_path / "sheet.png", columns=0)
    assert not (tmp_path / "sheet.png").exists()


# --- any robot ------------------------------------------------------------------------------------


def test_picture_sizes_are_the_kr270s_scaled_by_reach_and_rating():
    kr270, ur5e = load_robot(), load_robot(ASSET_ARMS["ur5e"])
    assert Sizes.of(kr270) == Sizes(scene.ARROW_M_PER_N, scene.ARROW_WIDTH_M, scene.MARKER_RADIUS_M,
                                    scene.SMR_HALO_RADIUS_M, scene.FRAME_MARGIN_M)
    reach = ur5e.reach_mm / kr270.reach_mm
    sizes = Sizes.of(ur5e)
    assert sizes.frame_margin_m == pytest.approx(scene.FRAME_MARGIN_M * reach, rel=1e-12)
    assert sizes.marker_radius_m == pytest.approx(scene.MARKER_RADIUS_M * reach, rel=1e-12)
    # an arrow at the robot's rating is as long, relative to its reach, as the KR 270's at its own
    assert sizes.arrow_m_per_N * ur5e.rated_force_N == \
        pytest.approx(scene.ARROW_M_PER_N * kr270.rated_force_N * reach, rel=1e-12)


@pytest.mark.parametrize("name", ["ur5e", "iiwa14"])
def test_any_robot_fills_its_snapshot_as_the_kr270_does(name, tmp_path):
    """The camera frames the robot's reach: a 1.4 m arm is no speck in a 3.2 m robot's view."""
    if render_backend.offscreen_backend() is None:
        pytest.skip("no offscreen OpenGL back-end (EGL or OSMesa) works on this machine")
    robot = load_robot(ASSET_ARMS[name])
    home = robot.keyframes["home"]
    with SnapshotRenderer(W, H, robot) as r:
        covered = _changed(r.render(home), r.render(home, geomgroups=(0,))).mean()
    assert 0.05 < covered < 0.6
    paths = render_experiments(PoseSet.unloaded(home[None]), tmp_path, width=W, height=H,
                               robot=robot)
    assert [p.name for p in paths] == ["pose_01.png"]


def test_a_robot_without_a_scene_is_drawn_on_a_floor_of_its_own(tmp_path):
    robot = load_robot(write_test_arm(tmp_path))  # a model file with no scene.xml beside it
    spec = scene_spec(robot)
    assert [g.name for g in spec.worldbody.geoms] == ["testbed_floor"] and len(spec.lights) == 2
    assert [g.name for g in scene_spec(load_robot()).worldbody.geoms] == ["floor"]  # scene.xml's
    if render_backend.offscreen_backend() is None:
        return
    with SnapshotRenderer(W, H, robot) as r:
        assert r.render(robot.test_q_rad, geomgroups=(0,)).std() > 5  # the checker floor shows


def test_a_snapshot_labels_its_pose_in_the_controllers_angles(tmp_path, monkeypatch):
    """The FANUC's J3 is measured from the horizontal on its controller (q3_model = q3 + q2): the
    label shows the angles of the plan's columns, the ones the operator reads on the pendant."""
    if render_backend.offscreen_backend() is None:
        pytest.skip("no offscreen OpenGL back-end (EGL or OSMesa) works on this machine")
    import testbed.rendering.snapshots as snapshots_module

    robot = load_robot(ASSET_ARMS["fanuc"])
    q_model = robot.keyframes["home"][None] + np.deg2rad([[10.0, 20.0, 15.0, 0.0, 30.0, 0.0]])
    shown = []
    original = snapshots_module.label
    monkeypatch.setattr(snapshots_module, "label",
                        lambda rgb, title, q_table, *rest: (shown.append(q_table),
                                                            original(rgb, title, q_table, *rest)))
    render_experiments(PoseSet.unloaded(q_model), tmp_path, width=W, height=H, robot=robot)
    controller_deg = np.rad2deg(robot.to_controller(q_model[0]))
    np.testing.assert_allclose(shown[0], controller_deg, atol=1e-9)
    assert abs(controller_deg[2] - np.rad2deg(q_model[0, 2])) > 1  # the two differ at this pose
