"""``python -m testbed check``: a plan's poses against the work cell, or the robot's collision model
without one, per pose and per constraint."""

from __future__ import annotations

import re

from testbed.__main__ import main as run_testbed
from testbed.cli.check import main

HEADER = "q1_deg,q2_deg,q3_deg,q4_deg,q5_deg,q6_deg\n"
SEEN = "29.7,-60,60,0,-60,0\n"
ARM_IN_THE_BEAM = "-136.0,-94.8,91.0,-230.1,-104.3,215.4\n"
FOREARM_IN_TABLE = "-35.5,-6.2,27.1,-148.9,-66.8,217.0\n"


def plan(tmp_path, *rows, header=HEADER):
    path = tmp_path / "plan.csv"
    path.write_text(header + "".join(rows))
    return str(path)


def test_a_plan_that_keeps_the_cell_passes_with_every_margin(tmp_path, capsys):
    assert main(["--plan", plan(tmp_path, SEEN, SEEN), "--scenario", "cell"]) == 0
    out = capsys.readouterr().out
    assert "2 poses of kr270.xml in the cell of 'cell' (clearance 20 mm, beam clearance 10 mm" in out
    assert re.search(r"\n    1 +>= \+50 ok +\+\d+\.\d ok +\+17\.8 ok\n", out)
    assert "\n2 of 2 poses keep C5-C7\nnote: rows 2 repeat an earlier pose" in out
    assert "\n2 of 2 poses keep C5-C7 in the real cell with probability >= 0.99\n" in out


def test_failing_poses_are_refused_naming_the_constraint_and_exit_1(tmp_path, capsys):
    path = plan(tmp_path, SEEN, ARM_IN_THE_BEAM, FOREARM_IN_TABLE)
    assert run_testbed(["check", "--plan", path, "--scenario", "cell"]) == 1
    out = capsys.readouterr().out
    assert re.search(r"\n    2 .* -\d+\.\d FAIL .* refused\n", out)
    assert "\npose 2: C6 line of sight: the beam crosses link_2 collision geom 1" in out
    assert "\npose 3: C5 collision: box 'fixture table' and link_4 collision geom" in out
    assert "\n1 of 3 poses keep C5-C7; 2 do not (C5: 1, C6: 2, C7: 0)\n" in out


def test_a_pose_on_its_nominal_constraint_is_refused_for_the_cell_on_the_day(tmp_path, capsys):
    """Row 8 of the cell example's plan, made without margins: it keeps C5-C7 in the nominal cell,
    but its SMR meets the beam 0.1° inside the acceptance, where the registration's 10 mm move the
    beam by 0.3° (σ): the real cell keeps it with 0.63."""
    row = "13.371,-48.718,8.811,325.074,48.446,-286.817\n"
    assert main(["--plan", plan(tmp_path, row), "--scenario", "cell"]) == 1
    out = capsys.readouterr().out
    assert "\n1 of 1 poses keep C5-C7\n" in out
    assert re.search(r"\n    1 .* \+0\.10 \(0\.31\) 0\.63\d\d +0\.63\d\d   short\n", out)
    assert "0 of 1 poses keep C5-C7 in the real cell with probability >= 0.99; short: pose 1" in out


def test_a_users_cell_comes_from_a_configuration(tmp_path, capsys):
    (tmp_path / "c.toml").write_text("[scenario]\nname = 'geometric'\n[plan]\nm = 12\n[cell]\n"
                                     "boxes = [{name = 'post', centre_mm = [1800, 0, 1000], "
                                     "half_size_mm = [100, 100, 1000]}]\n")
    home = "0,-90,90,0,0,0\n"
    assert main(["--plan", plan(tmp_path, home), "--config", str(tmp_path / "c.toml")]) == 1
    assert "C5 collision: box 'post' and tool0 collision geom" in capsys.readouterr().out
    assert main(["--plan", plan(tmp_path, home), "--scenario", "cell"]) == 1  # the SMR faces down
    out = capsys.readouterr().out
    assert "\npose 1: C7 acceptance:" in out and "C5 collision:" not in out


def test_a_scenario_without_a_cell_checks_the_robots_collision_model(tmp_path, capsys):
    assert main(["--plan", plan(tmp_path, SEEN), "--scenario", "geometric"]) == 0
    out = capsys.readouterr().out
    assert "1 poses of kr270.xml in 'geometric' (no work cell" in out
    assert out.endswith("1 of 1 poses keep the robot's collision clearance\n")


def test_bad_input_is_refused_with_a_message(tmp_path, capsys):
    assert main(["--plan", plan(tmp_path, SEEN)]) == 2
    assert "give the scenario: --scenario NAME" in capsys.readouterr().err
    assert main(["--plan", plan(tmp_path, "29.7,-60,60,0,-60\n", header="q1_deg,q2_deg,q3_deg,"
                                  "q4_deg,q5_deg\n"), "--scenario", "cell"]) == 2
    assert "q6_deg" in capsys.readouterr().err
    assert main(["--plan", str(tmp_path / "none.csv"), "--scenario", "cell"]) == 2
    assert "does not exist" in capsys.readouterr().err
    assert main(["--plan", plan(tmp_path, SEEN), "--scenario", "nope"]) == 2
    assert "unknown scenario 'nope'" in capsys.readouterr().err
