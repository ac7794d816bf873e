"""The cell's batched checks C5-C7 against MuJoCo done the slow way, and constructed refusals.

The random-pose comparison runs on 2,000 poses here (a few seconds); set
TESTBED_CELL_REFERENCE_POSES=10000 to run the issue's 10,000 (about 30 s on one core).
"""

from __future__ import annotations

import dataclasses
import os

import numpy as np
import pytest
from cell_reference import PairDistances, forward_contacts

from testbed.cell import REPORT_RANGE_MM, CellChecker, CellModel
from testbed.errors import InputError
from testbed.scenario import get_scenario

POSES = int(os.environ.get("TESTBED_CELL_REFERENCE_POSES", "2000"))
SCENARIO = get_scenario("cell")
# Constructed poses, [deg]: every constraint held; A6 turned half a turn from it (only C7 fails);
# the forearm in the fixture table (C5); the upper arm between the tracker and the SMR (C6 only).
SEEN_DEG = (29.7, -60.0, 60.0, 0.0, -60.0, 0.0)
TURNED_AWAY_DEG = (30.0, -60.0, 90.0, 0.0, -90.0, 180.0)
FOREARM_IN_TABLE_DEG = (-35.5, -6.2, 27.1, -148.9, -66.8, 217.0)
ARM_IN_THE_BEAM_DEG = (-136.0, -94.8, 91.0, -230.1, -104.3, 215.4)


@pytest.fixture(scope="module")
def cell(robot):
    return CellModel.of(robot, SCENARIO)


@pytest.fixture(scope="module")
def random_poses(robot):
    return robot.random_configurations(np.random.default_rng(5), POSES)


@pytest.fixture(scope="module")
def batch(cell, random_poses):
    with CellChecker(cell) as checker:
        return checker.check(random_poses)


def check(cell, *poses_deg):
    with CellChecker(cell) as checker:
        return checker.check(np.deg2rad(np.array(poses_deg, dtype=float)))


@pytest.fixture(scope="module")
def seen_poses(robot, chain):
    """Random poses where C7 holds (the SMR faces the head), as the planners' sampler gives the
    checks: by the estimator's chain, from 10,000 random configurations (about 400)."""
    q = robot.random_configurations(np.random.default_rng(6), 10_000)
    pose = chain.forward(q)
    to_head = SCENARIO.tracker.head_mm - pose.point("smr")
    cosine = np.einsum("ij,ij->i", to_head, pose.tool_rotation @ np.asarray(SCENARIO.tracker.smr_axis))
    cosine /= np.linalg.norm(to_head, axis=1)
    return q[cosine > np.cos(np.deg2rad(SCENARIO.tracker.acceptance_half_angle_deg - 0.5))]


def test_verdicts_and_margins_are_mj_forwards_contact_list(cell, random_poses, batch):
    c5, c6, smr, axis = forward_contacts(cell, random_poses, SCENARIO.cell.clearance_mm)
    np.testing.assert_array_equal(batch.collision_free, c5 >= 0)
    np.testing.assert_array_equal(batch.in_sight, c6 >= 0)
    np.testing.assert_allclose(batch.collision_margin_mm, np.minimum(c5, REPORT_RANGE_MM), atol=1e-3)
    np.testing.assert_allclose(batch.sight_margin_mm, np.minimum(c6, REPORT_RANGE_MM), atol=1e-3)
    to_head = cell.head_m - smr
    cosine = np.einsum("ij,ij->i", to_head, axis) / np.linalg.norm(to_head, axis=1)
    np.testing.assert_allclose(batch.incidence_deg, np.rad2deg(np.arccos(cosine)), atol=1e-9)


def test_verdicts_are_the_per_pair_distances_of_a_scene_built_apart(robot, random_poses, batch):
    """Pairs listed from the body tree, one mj_geomDistance each: same verdict at every pose,
    same margin to 1e-6 mm wherever the geoms do not overlap (GJK's tolerance is 1 µm)."""
    reference = PairDistances(robot, SCENARIO.cell, SCENARIO.tracker, hulls=True)
    c5, c6 = reference.margins(random_poses, SCENARIO.cell.clearance_mm)
    np.testing.assert_array_equal(batch.collision_free, c5 >= 0)
    np.testing.assert_array_equal(batch.in_sight, c6 >= 0)
    apart = c5 > -SCENARIO.cell.clearance_mm
    assert apart.sum() > POSES / 4 and (~batch.collision_free).sum() > POSES / 10  # both occur
    np.testing.assert_allclose(batch.collision_margin_mm[apart],
                               np.minimum(c5, REPORT_RANGE_MM)[apart], atol=1e-6)
    clear = c6 > -SCENARIO.cell.beam_clearance_mm
    np.testing.assert_allclose(batch.sight_margin_mm[clear], np.minimum(c6, REPORT_RANGE_MM)[clear],
                               atol=1e-6)


def test_the_beam_crosses_geometry_exactly_where_one_ray_per_pose_hits_it(robot, random_poses,
                                                                           batch):
    """mj_ray intersects the robot's and the cell's boxes exactly: the beam's segment (its
    capsule's axis) is blocked where the ray hits before the standoff."""
    blocked = PairDistances(robot, SCENARIO.cell, SCENARIO.tracker, hulls=False).ray_blocked(
        random_poses)
    crosses = batch.sight_margin_mm + SCENARIO.cell.beam_clearance_mm <= 0
    assert 0.1 * POSES < blocked.sum() < 0.9 * POSES
    np.testing.assert_array_equal(crosses, blocked)


def test_threads_give_the_verdicts_and_margins_of_one(cell, random_poses, batch):
    with CellChecker(cell, threads=3) as checker:
        threaded = checker.check(random_poses)
    for name in ("collision_margin_mm", "collision_pair", "sight_margin_mm", "sight_blocker",
                 "incidence_deg", "elevation_deg"):
        np.testing.assert_array_equal(getattr(threaded, name), getattr(batch, name), err_msg=name)


def test_the_verdicts_alone_are_mj_forwards_where_the_smr_faces_the_tracker(cell, seen_poses):
    """:meth:`CellChecker.feasible`, its margins at the thresholds, against the reference's full
    contact list: the same verdict at every pose, in one thread and in three."""
    c5, c6, _, _ = forward_contacts(cell, seen_poses, SCENARIO.cell.clearance_mm)
    expected = (c5 >= 0) & (c6 >= 0)
    assert len(seen_poses) > 300 and 0.2 < expected.mean() < 0.9  # both verdicts occur
    with CellChecker(cell) as checker:
        np.testing.assert_array_equal(checker.feasible(seen_poses), expected)
    with CellChecker(cell, threads=3) as checker:
        np.testing.assert_array_equal(checker.feasible(seen_poses), expected)


def test_the_verdicts_alone_are_the_checks_at_random_poses_and_constructed_ones(cell, random_poses,
                                                                                batch):
    with CellChecker(cell) as checker:
        np.testing.assert_array_equal(checker.feasible(random_poses), batch.feasible)
        constructed = np.deg2rad([SEEN_DEG, TURNED_AWAY_DEG, FOREARM_IN_TABLE_DEG,
                                  ARM_IN_THE_BEAM_DEG])
        np.testing.assert_array_equal(checker.feasible(constructed), [True, False, False, False])
        assert checker.feasible(np.empty((0, 6))).shape == (0,)


def test_the_verdicts_alone_hold_with_a_clearance_wider_than_the_beam(robot, seen_poses):
    """A C5 clearance beyond twice the beam's radius: the beam's margin (minus half the clearance)
    is larger than its radius, and its pairs are still reported from touching."""
    wide = dataclasses.replace(SCENARIO.cell, clearance_mm=60.0, beam_clearance_mm=4.0)
    with CellChecker(CellModel.build(robot, wide, SCENARIO.tracker)) as checker:
        np.testing.assert_array_equal(checker.feasible(seen_poses),
                                      checker.check(seen_poses).feasible)


def test_incidence_is_the_angle_the_estimators_chain_gives(cell, chain, random_poses, batch):
    """The other engine: pinocchio's tool frame turns the SMR's opening axis, its SMR the beam."""
    pose = chain.forward(random_poses)
    axis = pose.tool_rotation @ np.asarray(SCENARIO.tracker.smr_axis)
    to_head = SCENARIO.tracker.head_mm - pose.point("smr")
    cosine = np.einsum("ij,ij->i", to_head, axis) / np.linalg.norm(to_head, axis=1)
    np.testing.assert_allclose(batch.incidence_deg, np.rad2deg(np.arccos(cosine)), atol=1e-6)
    np.testing.assert_array_equal(batch.accepted, batch.incidence_deg <= 30.0)


def test_a_pose_the_tracker_sees_keeps_every_constraint(cell):
    result = check(cell, SEEN_DEG)
    assert result.feasible[0] and result.refusal(0) == ""
    assert result.collision_margin_mm[0] == REPORT_RANGE_MM and result.sight_margin_mm[0] > 5
    assert 10 < result.acceptance_margin_deg[0] < 30


def test_the_forearm_in_the_table_is_refused_naming_c5_and_its_margin(cell):
    result = check(cell, FOREARM_IN_TABLE_DEG)
    message = result.refusal(0)
    margin = result.collision_margin_mm[0]
    assert margin < -100
    assert message.startswith("pose 1: C5 collision: box 'fixture table' and link_4 collision geom")
    assert f"overlap by {-margin - 20:.1f} mm" in message and f"(margin {margin:+.1f} mm)" in message


def test_the_arm_between_tracker_and_smr_is_refused_naming_c6_and_its_margin(cell):
    result = check(cell, ARM_IN_THE_BEAM_DEG)
    assert result.collision_free[0] and result.accepted[0] and not result.in_sight[0]
    margin = result.sight_margin_mm[0]
    assert result.refusal(0) == (f"pose 1: C6 line of sight: the beam crosses link_2 collision geom "
                                 f"1, inside its 10 mm clearance (margin {margin:+.1f} mm)")


def test_the_smr_turned_away_is_refused_naming_c7_and_its_margin(cell):
    result = check(cell, TURNED_AWAY_DEG)
    assert result.collision_free[0] and result.in_sight[0] and not result.accepted[0]
    angle = result.incidence_deg[0]
    assert angle > 120
    assert result.refusal(0) == (f"pose 1: C7 acceptance: the beam meets the SMR {angle:.1f}° off "
                                 f"its opening axis, beyond the 30° half-angle (margin "
                                 f"{30 - angle:+.1f}°)")


def test_the_tool_never_blocks_a_beam_inside_the_acceptance_cone(cell, batch):
    """The standoff: where C7 holds, the SMR's own tool is never within the beam's clearance."""
    tool = [g for g, label in enumerate(cell.labels) if label.startswith("tool0")]
    seen = batch.accepted
    assert seen.sum() > POSES / 50
    blocked_by_tool = ~batch.in_sight & np.isin(batch.sight_blocker, tool)
    assert not (seen & blocked_by_tool).any()
    assert (~seen & blocked_by_tool).sum() > POSES / 20  # the tool does block beams from behind


def test_a_tracker_elevation_range_is_a_c7_limit(robot, chain):
    tracker = dataclasses.replace(SCENARIO.tracker, elevation_range_deg=(-10.0, 15.0))
    ranged = CellModel.build(robot, SCENARIO.cell, tracker)
    result = check(ranged, SEEN_DEG)
    with CellChecker(ranged) as checker:
        assert not checker.feasible(np.deg2rad([SEEN_DEG]))[0]
    beam = chain.position(np.deg2rad([SEEN_DEG]))[0] - tracker.head_mm
    elevation = np.rad2deg(np.arcsin(beam[2] / np.linalg.norm(beam)))  # axes parallel to the base's
    assert result.elevation_deg[0] == pytest.approx(elevation, abs=1e-6)
    assert 15 < elevation < 25 and result.acceptance_margin_deg[0] > 0 and not result.accepted[0]
    assert result.elevation_margin_deg[0] == pytest.approx(15.0 - elevation)
    assert result.refusal(0) == (f"pose 1: C7 tracker elevation: the beam's elevation "
                                 f"{elevation:.1f}° is outside the tracker's range [-10, 15]° "
                                 f"(margin {15 - elevation:+.1f}°)")
    assert np.isinf(check(CellModel.of(robot, SCENARIO), SEEN_DEG).elevation_margin_deg).all()


@pytest.mark.parametrize("poses", [np.zeros((3, 5)), np.full((2, 6), np.nan), np.zeros(6)])
def test_poses_of_the_wrong_shape_or_not_finite_are_refused(cell, poses):
    with CellChecker(cell) as checker:
        for method in (checker.check, checker.feasible):
            with pytest.raises(InputError, match=r"shape \(N, 6\)"):
                method(poses)


def test_a_scenario_without_a_cell_is_refused_naming_it(robot):
    with pytest.raises(InputError, match="the 'geometric' scenario has no work cell"):
        CellModel.of(robot, get_scenario("geometric"))
