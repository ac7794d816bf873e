"""The plan as a measuring tour and the tour as a robot program (testbed/program/, export-program).

Numbers are checked against what does not share the code under test: brute force over every order,
the exact optimum for the lower bound, PTP times in closed form, MuJoCo at a denser sampling than
the planner's, the planners' objective for ρ0, and a syntax check that is shown to fail on each
fault it names.
"""

from __future__ import annotations

import dataclasses
import itertools
import re

import numpy as np
import pandas as pd
import pytest

from testbed.__main__ import main as run_testbed
from testbed.cell import CellChecker, CellModel
from testbed.errors import InputError
from testbed.pose_set import PoseSet
from testbed.program import ProgramSettings, plan_tour, shortest_tour
from testbed.program.krl import require_krl
from testbed.program.krl_syntax import check_module
from testbed.program.tour import held_karp_bound, one_tree_bound, tour_cost
from testbed.program.transitions import TransitionPlanner
from testbed.program.travel_time import axis_speeds_rad_s, ptp_time_matrix_s, ptp_time_s
from testbed.resolution import resolve
from testbed.robot.robot_model import ASSETS_DIR, KR270_MJCF, load_robot
from testbed.scenario.cell_spec import Sphere

PLAN = ASSETS_DIR.parent / "results" / "example-cell" / "plan.csv"
FANUC = ASSETS_DIR / "fanuc_r2000ic_165f" / "r2000ic_165f.xml"
IIWA = ASSETS_DIR / "kuka_iiwa_14" / "iiwa14.xml"


@pytest.fixture(scope="module")
def kr270():
    return load_robot(KR270_MJCF)


@pytest.fixture(scope="module")
def cell_scenario(kr270):
    return resolve("cell", kr270)


@pytest.fixture(scope="module")
def cell(kr270, cell_scenario):
    return CellModel.of(kr270, cell_scenario)


@pytest.fixture(scope="module")
def exported(tmp_path_factory):
    """The committed cell example's plan exported as KRL (and CSV) by the command."""
    out = tmp_path_factory.mktemp("program")
    status = run_testbed(["export-program", "--plan", str(PLAN), "--format", "krl",
                           "--out", str(out)])
    assert status == 0
    return out


def _module(out):
    src = (out / "calib_tour.src").read_bytes().decode("ascii")
    dat = (out / "calib_tour.dat").read_bytes().decode("ascii")
    return src, dat


def test_the_exported_krl_module_passes_the_syntax_check(exported, kr270):
    src, dat = _module(exported)
    module = check_module(src, dat, "calib_tour", kr270)
    assert module.problems == []
    assert module.name == "CALIB_TOUR"
    assert module.targets[0] == module.targets[-1] == "XHOME"
    assert set(module.targets) == set(module.points)  # one E6AXIS per point moved to
    assert "C_PTP" not in src.upper() and src.count("WAIT FOR $IN[READ_IN]") == 12
    assert src.count("\r\n") == len(src.splitlines())  # the controller's Windows text files


def test_every_planned_pose_appears_once_in_the_tours_order(exported, kr270):
    src, dat = _module(exported)
    module = check_module(src, dat, "calib_tour", kr270)
    table = pd.read_csv(exported / "calib_tour.csv")
    rows = table.loc[table["kind"] == "pose", "plan_row"].to_numpy()
    assert sorted(rows) == list(range(1, 13))
    plan = pd.read_csv(PLAN)
    measured = [t for t in module.targets if t.startswith("XM")]
    assert measured == [f"XM{k:02d}" for k in range(1, 13)]
    for target, row in zip(measured, rows, strict=True):  # the .dat's angles are the plan row's
        np.testing.assert_allclose(module.points[target][:6], plan.iloc[row - 1, :6], atol=5e-7)
    # the .src's comments name the same rows in the same order
    assert [int(r) for r in re.findall(r"plan row (\d+)\r?$", src, re.M)] == list(rows)


def test_every_move_of_the_cell_example_is_free_at_a_denser_sampling(exported, kr270, cell):
    table = pd.read_csv(exported / "calib_tour.csv")
    q = kr270.from_controller(kr270.from_table_units(table[list(kr270.joint_columns)].to_numpy()))
    samples = []
    for a, b in zip(q[:-1], q[1:], strict=True):
        count = max(2, int(np.ceil(np.rad2deg(np.abs(b - a)).max() / 0.1)) + 1)  # 0.1°, not 0.25°
        t = np.linspace(0, 1, count)[:, None]
        samples.append((1 - t) * a + t * b)
    with CellChecker(cell) as checker:
        result = checker.check(np.concatenate(samples))
    assert result.collision_free.all(), result.refusals()[:3]
    assert (table["kind"] == "via").sum() > 0  # the example needs via points: the test has teeth


def test_rho0_of_the_toured_plan_equals_the_plans(exported, kr270, cell_scenario):
    from testbed.planning.objective import Objective
    from testbed.planning.problem import PlanningProblem

    table = pd.read_csv(exported / "calib_tour.csv")
    poses = table[table["kind"] == "pose"].drop(columns=["step", "kind", "plan_row", "change_load",
                                                         "move_s", "settle_s", "measure_s"])
    toured = PoseSet.from_frame(poses.reset_index(drop=True), kr270)
    plan = PoseSet.read_csv(PLAN, kr270)
    assert not np.array_equal(toured.q_rad, plan.q_rad)  # the order did change
    objective = Objective(PlanningProblem(cell_scenario, len(plan)))
    values = [objective.rho0_mm(p.q_rad[None], -p.wrench.force_N[None, :, 2])[0]
              for p in (plan, toured)]
    assert values[1] == pytest.approx(values[0], rel=1e-9)


def _with(text: str, old: str, new: str) -> str:
    assert old in text
    return text.replace(old, new, 1)


@pytest.mark.parametrize("fault, where, expected", [
    (("\r\nEND\r\n", "\r\n"), "src", "DEF/END unbalanced"),
    (("PTP XM01 ;", "PTP XM01 C_PTP ;"), "src", "approximates"),
    (("PTP XM01 ;", "PTP XM99 ;"), "src", "does not declare"),
    (("WAIT SEC SETTLE_S", "WAIT SEC READ_SEC"), "src", "does not declare"),
    (("ENDDAT", "DECL INT SPARE=1\r\nENDDAT"), "dat", "never used"),
    (("DECL INT READ_IN=1", "DECL INT READ_IN=1\r\nDECL INT READ_IN=2"), "dat", "declared twice"),
    (("DEFDAT CALIB_TOUR", "DEFDAT OTHER"), "dat", "in a file named"),
    (("ENDDAT", ""), "dat", "not closed"),
    (("DECL E6AXIS XHOME={A1 0.000000,", "DECL E6AXIS XHOME={"), "dat", "not an E6AXIS"),
    (("DECL INT READ_OUT=1", "DECL REAL READ_OUT=1.0"), "dat", "not INT"),
    (("XHOME={A1 0.000000,A2 -90.000000", "XHOME={A1 0.000000,A2 -150.000000"), "dat", "limits"),
    (("$OUT[READ_OUT]=FALSE", "$OUT[READ_OUT]=FALSE\r\nLIN XHOME"), "src", "outside the checked"),
])
def test_the_syntax_check_names_each_fault(exported, kr270, fault, where, expected):
    src, dat = _module(exported)
    if where == "src":
        src = _with(src, *fault)
    else:
        dat = _with(dat, *fault)
    problems = check_module(src, dat, "calib_tour", kr270).problems
    assert any(expected in p for p in problems), problems


def test_the_syntax_check_refuses_long_and_reserved_names(exported, kr270):
    src, dat = _module(exported)
    long = "X" + "A" * 24  # 25 characters
    problems = check_module(src.replace("XHOME", long), dat.replace("XHOME", long), "calib_tour",
                            kr270).problems
    assert any("beyond KRL's 24" in p for p in problems)
    problems = check_module(src.replace("SETTLE_S", "HALT"), dat.replace("SETTLE_S", "HALT"),
                            "calib_tour", kr270).problems
    assert any("keyword" in p for p in problems)


def test_a_straight_move_across_the_fixture_table_gets_a_via_point(kr270, cell):
    """Two poses on either side of the table, the tool at table height: A1 sweeps the tool
    through it; the planner goes round, and every leg is free at a denser sampling."""
    a = np.deg2rad([-75.0, -20.0, 10.0, 0.0, 60.0, 0.0])
    b = np.deg2rad([5.0, -20.0, 10.0, 0.0, 60.0, 0.0])
    t = np.linspace(0, 1, 401)[:, None]
    with CellChecker(cell) as checker:
        ends = checker.check(np.array([a, b]))
        straight = checker.check((1 - t) * a + t * b)
        assert ends.collision_free.all() and not straight.collision_free.all()
        worst = straight.collision_pair[np.argmin(straight.collision_margin_mm)]
        assert "box 'fixture table'" in [cell.labels[g] for g in worst]
        settings = ProgramSettings()
        planner = TransitionPlanner(checker, kr270, kr270.keyframes["home"],
                                    axis_speeds_rad_s(kr270, 100.0), settings)
        transition = planner.transition(a, b, "across the table")
        assert len(transition.via_rad) >= 1
        points = [a, *transition.via_rad, b]
        for p, q in zip(points[:-1], points[1:], strict=True):
            leg = checker.check((1 - t) * p + t * q)
            assert leg.collision_free.all()
    # no detour is quicker than the straight move; this one lifts the arm while A1, the slowest
    # axis, turns, and costs nothing: the time is A1's 80° at 105°/s either way
    straight_s = ptp_time_s(kr270, a, b, axis_speeds_rad_s(kr270, 100.0))
    assert straight_s == pytest.approx(80 / 105)
    assert transition.time_s >= straight_s - 1e-12


def _random_costs(robot, m, seed):
    rng = np.random.default_rng(seed)
    q = robot.random_configurations(rng, m + 1)
    return ptp_time_matrix_s(robot, q, axis_speeds_rad_s(robot, 100.0))


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_the_exact_tour_equals_brute_force_on_seven_poses(kr270, seed):
    cost = _random_costs(kr270, 7, seed)
    best = min(tour_cost(cost, order) for order in itertools.permutations(range(1, 8)))
    tour = shortest_tour(cost)
    assert tour.exact and tour.gap == 0.0
    assert tour.cost == pytest.approx(best, rel=1e-12)
    assert sorted(tour.order) == list(range(1, 8))
    assert tour_cost(cost, tour.order) == pytest.approx(tour.cost, rel=1e-12)


@pytest.mark.parametrize("seed", [3, 4])
def test_the_heuristic_is_within_its_stated_bound_of_the_exact_tour(kr270, seed):
    cost = _random_costs(kr270, 11, seed)
    exact = shortest_tour(cost)
    heuristic = shortest_tour(cost, exact_up_to=0)
    assert not heuristic.exact and sorted(heuristic.order) == list(range(1, 12))
    # both bounds bound the optimum, whatever tour the ascent's step is scaled by
    plain = one_tree_bound(cost)
    raised = held_karp_bound(cost, 1.5 * exact.cost)
    assert plain <= raised * (1 + 1e-12) and raised <= exact.cost * (1 + 1e-9)
    assert heuristic.lower_bound <= exact.cost * (1 + 1e-9)
    assert exact.cost <= heuristic.cost * (1 + 1e-12)
    # the stated gap covers the heuristic's true distance from the optimum
    assert heuristic.cost / exact.cost - 1 <= heuristic.gap + 1e-12


def test_the_heuristic_states_a_gap_of_a_few_percent_on_forty_poses(kr270):
    cost = _random_costs(kr270, 40, 0)
    tour = shortest_tour(cost)
    assert not tour.exact and sorted(tour.order) == list(range(1, 41))
    assert one_tree_bound(cost) < tour.lower_bound <= tour.cost
    assert tour.gap < 0.05  # measured 3.5 %: the 1-tree alone leaves 12.7 %


def test_a_ptp_move_lasts_as_long_as_its_slowest_axis_in_the_controllers_angles(kr270):
    a = np.zeros(6)
    b = np.deg2rad([10.0, 0, 0, 0, 0, 20.0])
    speeds = axis_speeds_rad_s(kr270, 50.0)  # A1 105°/s, A6 175°/s at half speed
    assert ptp_time_s(kr270, a, b, speeds) == pytest.approx(max(10 / 52.5, 20 / 87.5), rel=1e-12)
    fanuc = load_robot(FANUC)
    # the controller's J2 alone by 10°: the model's θ2 and θ3 both turn (θ3 = J3 + J2)
    start = fanuc.from_controller(np.zeros(6))
    end = fanuc.from_controller(np.deg2rad([0, 10.0, 0, 0, 0, 0]))
    assert np.rad2deg(end - start)[2] == pytest.approx(10.0)
    assert ptp_time_s(fanuc, start, end, axis_speeds_rad_s(fanuc, 100.0)) == \
        pytest.approx(10 / 115, rel=1e-12)


def test_repeated_poses_are_measured_one_after_another(kr270, cell):
    plan = PoseSet.read_csv(PLAN, kr270)
    picked = PoseSet(plan.q_rad[[0, 3, 5]], type(plan.wrench).from_array(
        plan.wrench.as_array[[0, 3, 5]])).repeated(3)
    tour = plan_tour(picked, cell)
    rows = tour.plan_rows
    assert sorted(rows) == list(range(1, 10))
    assert [set(rows[i : i + 3]) for i in (0, 3, 6)] and all(
        len({(r - 1) // 3 for r in rows[i : i + 3]}) == 1 for i in (0, 3, 6))
    assert len(tour.tour.order) == 3
    assert tour.wait_time_s == pytest.approx(9 * 3.0)
    assert tour.total_time_s == pytest.approx(tour.move_time_s + 27.0)


def test_krl_is_refused_for_a_robot_whose_controller_does_not_run_krl(capsys):
    status = run_testbed(["export-program", "--plan", str(PLAN), "--format", "krl", "--out",
                           "/nonexistent/never", "--robot", str(FANUC)])
    err = capsys.readouterr().err
    assert status == 2 and "maker 'FANUC'" in err and "--format csv" in err
    with pytest.raises(InputError, match="language 'Sunrise'"):
        require_krl(load_robot(IIWA))  # KUKA's, but its controller runs Sunrise (Java)
    require_krl(load_robot(KR270_MJCF))


def test_a_plan_whose_poses_the_cell_forbids_is_refused(kr270, cell):
    plan = PoseSet.read_csv(PLAN, kr270)
    q = plan.q_rad.copy()
    q[4] = np.deg2rad([0.0, -10.0, 30.0, 0.0, 60.0, 0.0])  # the tool in the floor
    with pytest.raises(InputError, match=r"row 5: C5 collision"):
        plan_tour(PoseSet(q, plan.wrench), cell)


def test_the_program_package_may_not_import_the_truth():
    from test_layout import PACKAGE, violations

    path = PACKAGE / "program" / "probe.py"
    assert violations(path, "from testbed.truth.true_robot import TrueRobot\n")
    assert violations(path, "from testbed.estimator.serial_chain import SerialChain\n")
    assert not violations(path, "from testbed.cell import CellChecker\n"
                                "from testbed.pose_set import PoseSet\n")


def test_the_neutral_csv_carries_the_controllers_angles_and_reads_back_as_the_plan():
    from testbed.program.measuring_tour import MeasuringTour, Step
    from testbed.program.neutral_csv import program_table
    from testbed.program.tour import Tour

    fanuc = load_robot(FANUC)
    q = np.deg2rad([[10.0, 20.0, -15.0, 5.0, 30.0, 40.0], [-20.0, 10.0, 25.0, 0.0, -30.0, 0.0]])
    load = np.array([0, 0, -100.0, 0, 0, 0])
    home = fanuc.keyframes["home"]
    steps = (Step("home", home, 0, np.zeros(6), False, 0.0), Step("pose", q[1], 2, load, True, 1.0),
             Step("pose", q[0], 1, np.zeros(6), True, 0.5), Step("home", home, 0, np.zeros(6),
                                                                 False, 0.7))
    tour = MeasuringTour(steps, Tour(np.array([2, 1]), 2.2, 2.2, True), (), ProgramSettings())
    table = program_table(tour, fanuc)
    # FANUC's J3 is measured from the horizontal: J3 = θ3 − θ2
    assert table.loc[1, "q3_deg"] == pytest.approx(25.0 - 10.0)
    assert list(table["kind"]) == ["home", "pose", "pose", "home"]
    poses = table[table["kind"] == "pose"].reset_index(drop=True)
    back = PoseSet.from_frame(poses, fanuc, allow_extra=True)
    np.testing.assert_allclose(back.q_rad, q[[1, 0]], atol=1e-12)
    assert list(table["change_load"]) == [0, 1, 1, 0] and table["settle_s"].tolist() == [0, 2, 2, 0]


def test_a_model_file_with_malformed_speeds_is_refused(tmp_path):
    from testbed.errors import ModelFileError

    text = KR270_MJCF.read_text(encoding="utf-8").replace(
        'name="testbed:joint_speed_deg_s" data="105 101 107 122 113 175"',
        'name="testbed:joint_speed_deg_s" data="105 101 107 122 113"')
    path = tmp_path / "kr270.xml"  # the file has no meshes: it compiles anywhere
    path.write_text(text, encoding="utf-8")
    with pytest.raises(ModelFileError, match="must give 6 positive finite speeds"):
        load_robot(path)


def test_a_fanuc_plan_exports_as_the_neutral_csv_in_its_controllers_angles(tmp_path, capsys):
    from testbed.planning.problem import PlanningProblem
    from testbed.robot.wrench import Wrench

    fanuc = load_robot(FANUC)
    scenario = resolve("cell", fanuc)
    q, force = PlanningProblem(scenario, 12).sample_experiments(np.random.default_rng(5), 200)
    # five poses of one θ3 range (-40° to -3°), so that the tour's moves between them stay short
    keep = np.flatnonzero((q[:, 2] > np.deg2rad(-40)) & (q[:, 2] < np.deg2rad(-3)))[:5]
    q, force = q[keep], force[keep]
    plan = PoseSet(q, Wrench(np.column_stack([np.zeros((5, 2)), -force]), np.zeros((5, 3))))
    path = tmp_path / "plan.csv"
    plan.to_frame(fanuc).to_csv(path, index=False, float_format="%.17g")
    status = run_testbed(["export-program", "--plan", str(path), "--format", "csv", "--out",
                          str(tmp_path / "out"), "--robot", str(FANUC), "--settle-s", "0.5"])
    assert status == 0, capsys.readouterr().err
    assert sorted(p.name for p in (tmp_path / "out").iterdir()) == ["calib_tour.csv"]
    table = pd.read_csv(tmp_path / "out" / "calib_tour.csv")
    poses = table[table["kind"] == "pose"]
    back = PoseSet.from_frame(poses.reset_index(drop=True), fanuc, allow_extra=True)
    rows = poses["plan_row"].to_numpy() - 1
    np.testing.assert_allclose(back.q_rad, q[rows], rtol=0, atol=1e-12)
    np.testing.assert_allclose(-back.wrench.force_N[:, 2], force[rows], rtol=0, atol=1e-9)
    assert poses["settle_s"].eq(0.5).all() and sorted(rows) == list(range(5))


def test_a_move_no_via_point_frees_is_refused_naming_the_poses_and_the_collision():
    """A ball hangs where the FANUC's wrist passes while θ3 goes from home's 0° to 60°, the other
    joints at home: both ends keep the cell's clearance, but every via point retracting towards
    home (home itself is the move's start) lies on that same sweep, so no move keeps it, and the
    tour says so."""
    fanuc = load_robot(FANUC)
    scenario = resolve("cell", fanuc)
    cell = CellModel.cached(fanuc, dataclasses.replace(
        scenario.cell, spheres=(Sphere("ball", (1500.0, 0.0, 2690.0), 100.0),)), scenario.tracker)
    q = fanuc.keyframes["home"].copy()
    q[2] = np.deg2rad(60.0)
    with CellChecker(cell) as checker:
        band = np.zeros((31, 6))
        band[:, 2] = np.deg2rad(np.linspace(0, 60, 31))
        margins = checker.check(band).collision_margin_mm
        assert margins[0] >= 0 and margins[-1] >= 0 and margins.min() < 0
        planner = TransitionPlanner(checker, fanuc, fanuc.keyframes["home"],
                                    axis_speeds_rad_s(fanuc, 100.0), ProgramSettings())
        with pytest.raises(InputError, match=r"the move up the elbow is not free \(at \d+ % of "
                                             r"the way: C5 collision: sphere 'ball' and "):
            planner.transition(fanuc.keyframes["home"], q, "up the elbow")


def test_keeping_the_beam_during_moves_refuses_a_move_that_loses_it(kr270, cell):
    plan = PoseSet.read_csv(PLAN, kr270)
    a, b = plan.q_rad[11], plan.q_rad[8]  # rows 12 and 9: the SMR on the 30° acceptance limit
    with CellChecker(cell) as checker:
        planner = TransitionPlanner(checker, kr270, kr270.keyframes["home"],
                                    axis_speeds_rad_s(kr270, 100.0), ProgramSettings())
        free = planner.transition(a, b, "row 12 to row 9")
        path = np.concatenate([[a], free.via_rad, [b]])
        t = np.linspace(0, 1, 101)[:, None]
        sight = [checker.check((1 - t) * p + t * q) for p, q in zip(path[:-1], path[1:], strict=True)]
        assert not all((s.in_sight & s.accepted).all() for s in sight)  # it does lose the beam
        with pytest.raises(InputError, match="C[67] "):
            planner.transition(a, b, "row 12 to row 9", beam=True)


def test_a_plan_without_a_cell_is_toured_against_the_floor_and_the_robot_itself(tmp_path, capsys):
    """A scenario without a cell (the committed geometric example's plan) gets the campaign's
    robot-alone cell: the tour is written, every pose and move keeps the links and the floor clear;
    asking it to keep a beam there is refused with the fix."""
    plan = ASSETS_DIR.parent / "results" / "example-geometric" / "plan.csv"
    status = run_testbed(["export-program", "--plan", str(plan), "--format", "csv", "--scenario",
                          "geometric", "--out", str(tmp_path / "program")])
    assert status == 0, capsys.readouterr().err
    rows = pd.read_csv(tmp_path / "program" / "calib_tour.csv")
    poses = rows[rows["kind"] == "pose"]
    assert sorted(poses["plan_row"]) == list(range(1, len(pd.read_csv(plan)) + 1))
    text = pd.read_csv(tmp_path / "program" / "calib_tour.csv", dtype=str)
    decimals = text[[f"q{j}_deg" for j in range(1, 7)]].stack().str.partition(".")[2].str.len()
    assert decimals.max() <= 3  # the controller's 0.001 deg, not a radian round trip's digits
    status = run_testbed(["export-program", "--plan", str(plan), "--format", "csv", "--scenario",
                          "geometric", "--keep-beam", "--out", str(tmp_path / "again")])
    err = capsys.readouterr().err
    assert status == 2 and "--keep-beam" in err and "--scenario cell" in err
    assert not (tmp_path / "again").exists()
