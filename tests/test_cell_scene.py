"""The cell's MuJoCo scene: the robot's kinematics unchanged, the sites, the hulls, the obstacles."""

from __future__ import annotations

import dataclasses

import mujoco
import numpy as np
import pytest

from testbed.cell import CellChecker, CellModel
from testbed.errors import InputError
from testbed.robot.robot_model import ASSETS_DIR, SMR_SITE, load_robot
from testbed.scenario import get_scenario
from testbed.scenario.cell_spec import Box, CellSpec

SCENARIO = get_scenario("cell")
ROBOTS = ["kuka_kr270/kr270.xml", "universal_robots_ur5e/ur5e.xml", "kuka_iiwa_14/iiwa14.xml"]


@pytest.fixture(scope="module")
def cell(robot):
    return CellModel.of(robot, SCENARIO)


def placed(model, q):
    data = mujoco.MjData(model)
    data.qpos[: len(q)] = q
    mujoco.mj_forward(model, data)
    return data


@pytest.mark.parametrize("path", ROBOTS)
def test_the_scene_leaves_the_robots_kinematics_and_its_boxes_as_the_file_has_them(path, rng):
    """Bodies and the SMR where the robot's own file puts them; each box made a hull of its eight
    corners (the UR5e's box along a segment too); the smr site's z the opening axis."""
    robot = load_robot(ASSETS_DIR / path)
    cell = CellModel.of(robot, SCENARIO)
    alone = robot.spec().compile()
    names = [alone.geom(g).name or f"{alone.body(alone.geom_bodyid[g]).name}/collision"
             for g in range(alone.ngeom)]
    for q in robot.random_configurations(rng, 5):
        mine, theirs = placed(cell.model, q), placed(alone, q)
        for body in range(1, alone.nbody):
            np.testing.assert_allclose(mine.body(alone.body(body).name).xpos, theirs.xpos[body],
                                       atol=1e-12)
        np.testing.assert_allclose(mine.site(SMR_SITE).xpos, theirs.site(SMR_SITE).xpos, atol=1e-12)
        tool = theirs.body(robot.tool_body).xmat.reshape(3, 3)
        np.testing.assert_allclose(mine.site(SMR_SITE).xmat.reshape(3, 3)[:, 2],
                                   tool @ SCENARIO.tracker.smr_axis, atol=1e-12)
        boxes = [g for g in range(alone.ngeom) if alone.geom_type[g] == mujoco.mjtGeom.mjGEOM_BOX
                 and alone.geom_contype[g]]
        for box in boxes:
            corners = np.array([[x, y, z] for x in (-1, 1) for y in (-1, 1) for z in (-1, 1)])
            world = theirs.geom_xpos[box] + (corners * alone.geom_size[box]) @ theirs.geom_xmat[
                box].reshape(3, 3).T
            hull = _hull_vertices(cell.model, mine, _hull_of(cell, robot, alone, box))
            # MuJoCo keeps mesh vertices in single precision: 0.1 µm at these sizes
            assert np.abs(world[:, None] - hull[None]).max(-1).min(1).max() < 1e-7, names[box]
            assert len(hull) == 8


def _hull_of(cell, robot, alone, box):
    """The cell's geom that the robot file's geom ``box`` became (the k-th colliding of its body)."""
    body = alone.geom_bodyid[box]
    colliding = [g for g in range(alone.ngeom) if alone.geom_bodyid[g] == body
                 and (alone.geom_contype[g] or alone.geom_conaffinity[g])]
    name = alone.body(body).name
    return cell.model.geom(alone.geom(box).name or f"{name}/collision{colliding.index(box) + 1}").id


def _hull_vertices(model, data, geom):
    mesh = model.geom_dataid[geom]
    vertices = model.mesh_vert[model.mesh_vertadr[mesh]: model.mesh_vertadr[mesh] + model.mesh_vertnum[mesh]]
    return data.geom_xpos[geom] + vertices @ data.geom_xmat[geom].reshape(3, 3).T


def test_the_tracker_head_site_is_the_beams_pivot_and_the_cell_is_labelled(cell):
    data = placed(cell.model, np.zeros(6))
    np.testing.assert_allclose(data.site("tracker_head").xpos * 1000, [3500, -2000, 1500], atol=1e-9)
    labels = {label for label in cell.labels if label}
    assert {"the floor", "box 'fixture table'", "box 'safety fence'", "the tracker tripod",
            "the tracker head", "link_3 collision geom 2", "tool0 collision geom 3"} <= labels
    assert len(cell.robot_geoms()) == 15 and len(cell.cell_geoms()) == 5


def test_the_scene_compiles_and_steps_without_a_warning(cell):
    data = placed(cell.model, np.deg2rad([0, -90, 90, 0, 0, 0]))
    mujoco.mj_collision(cell.model, data)
    assert not any(w.number for w in data.warning)


def test_an_obstacle_on_the_robots_base_is_refused_naming_both(robot):
    for y_mm, where in ((550.0, "overlaps by 50.0 mm"), (612.5, "is 12.5 mm from")):
        cell = dataclasses.replace(SCENARIO.cell, boxes=(Box("crate", (0.0, y_mm, 100.0),
                                                             (100.0, 100.0, 100.0)),))
        with pytest.raises(InputError, match=rf"^\[cell\]: box 'crate' {where} the robot's base "
                                             r"\(base_link collision geom 1\), inside clearance_mm "
                                             r"= 20; move it clear of the base$"):
            CellModel.build(robot, cell, SCENARIO.tracker)
    cell = dataclasses.replace(SCENARIO.cell, boxes=(Box("crate", (0.0, 625.0, 100.0),
                                                         (100.0, 100.0, 100.0)),))
    assert CellModel.build(robot, cell, SCENARIO.tracker)  # 25 mm: outside the clearance


def test_a_users_mjcf_cell_is_checked_as_obstacles(robot, tmp_path):
    """A post where the arm stands at home is named; the same pose in the default cell is free."""
    path = tmp_path / "posts.xml"
    path.write_text('<mujoco><worldbody><geom name="post" type="box" size="0.1 0.1 1" pos="1.8 0 1"/>'
                    '<geom type="sphere" size="0.1" pos="0 3 1"/></worldbody></mujoco>')
    cell = CellModel.build(robot, CellSpec(mjcf=str(path)), SCENARIO.tracker)
    assert {"'post' of posts.xml", "'geom2' of posts.xml"} <= set(cell.labels)
    home = np.deg2rad([[0, -90, 90, 0, 0, 0]])
    with CellChecker(cell) as checker:
        assert "C5 collision: 'post' of posts.xml and tool0 collision geom" in \
            checker.check(home).refusal(0)
    with CellChecker(CellModel.of(robot, SCENARIO)) as checker:
        assert checker.check(home).collision_free[0]


@pytest.mark.parametrize("text, message", [
    (None, r"\[cell\] mjcf = '.*missing.xml' does not exist"),
    ("<mujoco><worldbody><body><joint/><geom size='0.1'/></body></worldbody></mujoco>",
     r"has joints \(unnamed\); the cell's own geometry must be fixed"),
    ("<mujoco><worldbody>", r"MuJoCo cannot read it"),
])
def test_a_bad_users_mjcf_is_refused(robot, tmp_path, text, message):
    path = tmp_path / "missing.xml"
    if text is not None:
        path.write_text(text)
    with pytest.raises(InputError, match=message):
        CellModel.build(robot, CellSpec(mjcf=str(path)), SCENARIO.tracker)
