"""The refusals of real-data input, through the commands a user runs: exit status 2, one message
naming the file, the value and the fix, no traceback, no output file.

The four of issue 20's "What must hold": a target column naming a site the model lacks, a
controller coupling that makes the map singular, a tracker transform that is not a rigid motion,
an identified model without the settings ``predict`` needs.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from robot_files import ASSET_ARMS

from testbed.cli import identify, measure, predict
from testbed.pose_set import POSITION_COLUMNS, PoseSet
from testbed.robot.robot_model import KR270_MJCF, load_robot

EXAMPLE = Path(__file__).resolve().parents[1] / "results" / "example-cell"
_SMR = '<site name="smr" pos="0.1 0 0.25" size="0.0191" material="smr" group="2"/>'
_SINGULAR = "1 0 0 0 0 0  0 1 0 0 0 0  0 1 0 0 0 0  0 0 0 1 0 0  0 0 0 0 1 0  0 0 0 0 0 1"


def _three_targets(folder: Path) -> Path:
    path = folder / "kr270_three.xml"
    path.write_text(KR270_MJCF.read_text(encoding="utf-8").replace(
        _SMR, _SMR + '<site name="smr_b" pos="-0.08 0.06 0.22" size="0.0191"/>'
                     '<site name="smr_c" pos="0.02 -0.1 0.18" size="0.0191"/>'), encoding="utf-8")
    return path


def _plan_with_a_stray_target(folder: Path, measured: bool) -> Path:
    """Two poses at each of the three targets; the fifth row names ``smr_d``."""
    robot = load_robot(_three_targets(folder))
    rows = PoseSet.unloaded(robot.random_configurations(np.random.default_rng(1), 2))
    table = rows.each_target(range(3)).to_frame(robot)
    table.loc[4, "target"] = "smr_d"
    if measured:
        for column in POSITION_COLUMNS:
            table[column] = 1000.0
    path = folder / ("measurements.csv" if measured else "plan.csv")
    table.to_csv(path, index=False)
    return path


def _singular_coupling(folder: Path) -> Path:
    fanuc = ASSET_ARMS["fanuc"].read_text(encoding="utf-8")
    start = fanuc.index('<numeric name="testbed:controller_coupling" data="')
    end = fanuc.index('"/>', start)
    path = folder / "singular.xml"
    path.write_text(fanuc[:start] + f'<numeric name="testbed:controller_coupling" data="{_SINGULAR}'
                    + fanuc[end:], encoding="utf-8")
    return path


def _scaled_transform(folder: Path) -> Path:
    """A cell configuration whose tracker transform scales by 1.001: not a rigid motion."""
    transform = np.eye(4)
    transform[:3, :3] *= 1.001
    transform[:3, 3] = (3500.0, -2000.0, 1500.0)
    (folder / "placement.txt").write_text(
        "\n".join(" ".join(f"{v:g}" for v in row) for row in transform) + "\n", encoding="utf-8")
    config = folder / "cell.toml"
    config.write_text("[scenario]\nname = 'cell'\n[tracker]\ntransform = 'placement.txt'\n",
                      encoding="utf-8")
    return config


def _without_weight(folder: Path) -> Path:
    """The committed cell example's identified.csv without the rows stating the arm's weight."""
    path = folder / "identified.csv"
    lines = (EXAMPLE / "identified.csv").read_text(encoding="utf-8").splitlines(keepends=True)
    path.write_text("".join(line for line in lines if not line.startswith(
        ("setting,gravity", "setting,tool.", "setting,compensator"))), encoding="utf-8")
    return path


def _cases(folder: Path):
    """(command, argv, what the message must say) of each refusal."""
    out = folder / "out.csv"
    plan = folder / "plan.csv"
    return {
        "a plan's target the model lacks": (
            measure, ["--robot", _three_targets(folder), "--plan",
                      _plan_with_a_stray_target(folder, measured=False), "--scenario", "geometric",
                      "--seed", "1", "--out", out],
            ["plan.csv: row 5, column target: 'smr_d' is not a target", "smr, smr_b, smr_c",
             "smr_<name>"]),
        "a measured target the model lacks": (
            identify, ["--robot", _three_targets(folder), "--measurements",
                       _plan_with_a_stray_target(folder, measured=True), "--scenario", "geometric",
                       "--out", out],
            ["measurements.csv: row 5, column target: 'smr_d' is not a target",
             "smr, smr_b, smr_c", "smr_<name>"]),
        "a singular coupling": (
            measure, ["--robot", _singular_coupling(folder), "--plan", plan, "--scenario",
                      "geometric", "--seed", "1", "--out", out],
            ["singular.xml", f"testbed:controller_coupling = '{_SINGULAR.replace('  ', ' ')}'",
             "is singular (det C = 0)", "one row per model joint and independent rows"]),
        "a transform that is not rigid": (
            identify, ["--config", _scaled_transform(folder), "--measurements",
                       EXAMPLE / "measurements.csv", "--out", out],
            ["placement.txt", "not orthonormal", "rigid best fit"]),
        "a model without its weight": (
            predict, ["--identified", _without_weight(folder), "--poses", EXAMPLE / "plan.csv",
                      "--out", out],
            ["identified.csv", "does not state whether its joint springs held", "identify again"]),
    }


@pytest.mark.parametrize("case", ["a plan's target the model lacks",
                                  "a measured target the model lacks", "a singular coupling",
                                  "a transform that is not rigid", "a model without its weight"])
def test_each_refusal_exits_2_with_the_value_and_the_fix_and_no_traceback(case, tmp_path, capsys):
    (tmp_path / "plan.csv").write_text((EXAMPLE / "plan.csv").read_text(encoding="utf-8"),
                                       encoding="utf-8")
    command, argv, said = _cases(tmp_path)[case]
    assert command.main([str(a) for a in argv]) == 2
    printed = capsys.readouterr()
    error = printed.err
    assert error.startswith("error: ") and error.count("\n") == 1, error
    assert "Traceback" not in error + printed.out
    for text in said:
        assert text in error, (text, error)
    assert not (tmp_path / "out.csv").exists()
