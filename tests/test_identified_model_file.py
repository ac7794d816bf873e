"""identified.csv is read strictly: every way a file can be wrong is refused, naming the row."""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np
import pytest
from kr270 import on_kr270

from testbed.errors import InputError
from testbed.estimator.identified_model import IdentifiedModel
from testbed.estimator.identified_model_file import read_identified_model, write_identified_model

EXAMPLE = Path(__file__).resolve().parents[1] / "results" / "example-geometric"


def _model(robot, name: str) -> IdentifiedModel:
    """A model of the scenario's parameters with made-up estimates (nothing is identified)."""
    scenario = on_kr270(name)
    params = scenario.parameters
    rng = np.random.default_rng(4)
    estimate = rng.normal(0.0, 1e-3, len(params))
    reduced = scenario.reduction
    combinations = tuple(reduced.combinations.get(n, n) if reduced else n for n in params.names)
    merged = (("smr.y_mm", "theta6"), ("smr.z_mm", "d6"), ("base.z_mm", "d1"),
              ("base.rot_z_rad", "theta1")) if reduced else ()
    placement = ((3500.0, -2000.0, 1500.0), (0.0, 0.0, 0.0)) if reduced else ((0.0,) * 3,) * 2
    return IdentifiedModel(robot, name, params, estimate, np.abs(estimate) / 10, combinations,
                           merged, (), scenario.tracker.frame, *placement)


def _edit(path: Path, prefix: str, line: str | None) -> None:
    """Replace (None: delete) the line that starts with ``prefix``."""
    lines = path.read_text().splitlines()
    index = next(i for i, text in enumerate(lines) if text.startswith(prefix))
    lines[index:index + 1] = [] if line is None else [line]
    path.write_text("\n".join(lines) + "\n")


EDITS = {
    "unknown column": (lambda p: p.write_text(re.sub("(?m)$", ",note", p.read_text())),
                       "unknown column(s) 'note'"),
    "columns out of order": (lambda p: p.write_text(p.read_text().replace(
        "kind,name,value,std,unit,combination", "name,kind,value,std,unit,combination", 1)),
        "in that order"),
    "unknown kind": (lambda p: _edit(p, "merged,smr.y_mm", "merge,smr.y_mm,,,mm,theta6"),
                     "unknown kind 'merge' (did you mean 'merged'?)"),
    "unknown setting": (lambda p: _edit(p, "setting,frame,", "setting,frames,tracker,,,"),
                        "unknown setting 'frames'"),
    "repeated setting": (lambda p: _edit(p, "setting,scenario", "setting,scenario,cell,,,\n"
                                         "setting,scenario,combined,,,"), "appears twice"),
    "missing setting": (lambda p: _edit(p, "setting,robot_sha256", None),
                        "missing setting(s) robot_sha256"),
    "other format": (lambda p: _edit(p, "setting,format", "setting,format,testbed-identified-9,,,"),
                     "'testbed-identified-9', not 'testbed-identified-1'"),
    "unknown frame": (lambda p: _edit(p, "setting,frame,", "setting,frame,laser,,,"),
                      "frame 'laser' is not a frame"),
    "unit of a setting": (lambda p: _edit(p, "setting,frame.x_mm", "setting,frame.x_mm,3500,,m,"),
                          "the unit of frame.x_mm is 'mm', not 'm'"),
    "unknown parameter": (lambda p: _edit(p, "parameter,a1,", "parameter,a9,0.1,0.01,mm,a9"),
                          "'a9' is not a parameter of kr270.xml"),
    "repeated parameter": (lambda p: _edit(p, "parameter,a2,", "parameter,a1,0.1,0.01,mm,a1"),
                           "parameter a1 appears twice"),
    "unit of a parameter": (lambda p: _edit(p, "parameter,a1,", "parameter,a1,0.1,0.01,m,a1"),
                            "the unit of a1 is 'mm', not 'm'"),
    "not a number": (lambda p: _edit(p, "parameter,a1,", "parameter,a1,0,1,0.01,mm,a1"),
                     "values but the header has 6 columns"),
    "not finite": (lambda p: _edit(p, "parameter,a1,", "parameter,a1,nan,0.01,mm,a1"),
                   "row 15, a1: 'nan' is not a finite number"),
    "negative std": (lambda p: _edit(p, "parameter,a1,", "parameter,a1,0.1,-0.01,mm,a1"),
                     "a1's std is negative"),
    "no combination": (lambda p: _edit(p, "parameter,a1,", "parameter,a1,0.1,0.01,mm,"),
                       "a1 has no combination"),
    "a value on a merged row": (lambda p: _edit(p, "merged,smr.y_mm", "merged,smr.y_mm,0.3,,mm,theta6"),
                                "a merged row has no value"),
    "merged into a stranger": (lambda p: _edit(p, "merged,smr.y_mm", "merged,smr.y_mm,,,mm,a6"),
                               "'a6' is not an identified parameter"),
    "merged and identified": (lambda p: _edit(p, "merged,smr.y_mm", "merged,a1,,,mm,d1"),
                              "merged 'a1' is identified"),
    "edited estimate": (lambda p: _edit(p, "parameter,base.x_mm", "parameter,base.x_mm,0.5,0.01,mm,"
                                        "base.x_mm"), "the file was edited"),
    "edited registration": (lambda p: _edit(p, "registration,T12", "registration,T12,0.5,,,"),
                            "registration T12 is 0.5"),
    "missing registration": (lambda p: _edit(p, "registration,T44", None),
                             "missing registration entries T44"),
    "changed robot file": (lambda p: _edit(p, "setting,robot_sha256", "setting,robot_sha256,00,,,"),
                           "changed after the identification"),
    "missing robot file": (lambda p: _edit(p, "setting,robot,", "setting,robot,/no/arm.xml,,,"),
                           "the robot '/no/arm.xml' cannot be used"),
}


@pytest.mark.parametrize("case", list(EDITS))
def test_a_wrong_identified_csv_is_refused_with_the_mistake_named(case, robot, tmp_path):
    path = tmp_path / "identified.csv"
    write_identified_model(path, _model(robot, "cell"))
    read_identified_model(path)  # the file as written is read
    edit, message = EDITS[case]
    edit(path)
    with pytest.raises(InputError) as error:
        read_identified_model(path)
    assert message in str(error.value) and str(path) in str(error.value)


def test_a_base_frame_model_has_no_registration_and_no_placement(robot, tmp_path):
    path = tmp_path / "identified.csv"
    write_identified_model(path, _model(robot, "geometric"))
    model = read_identified_model(path)
    assert model.registration is None and "registration" not in path.read_text()
    text = path.read_text()
    path.write_text(text + "registration,x_mm,1.0,,mm,\n")
    with pytest.raises(InputError, match="a base-frame model has no registration"):
        read_identified_model(path)
    path.write_text(text.replace("setting,frame.x_mm,0.0", "setting,frame.x_mm,10.0"))
    with pytest.raises(InputError, match="frame is 'base' but its placement"):
        read_identified_model(path)


def test_a_bare_parameter_table_is_named_as_such(tmp_path):
    """The table of earlier campaigns (``parameter,estimate,std,unit``) is not a model."""
    table = tmp_path / "identified.csv"
    table.write_text("parameter,estimate,std,unit\na1,0.1,0.01,mm\n", encoding="utf-8")
    with pytest.raises(InputError, match="holds only the parameters .* python -m testbed identify"):
        read_identified_model(table)


def test_the_committed_campaigns_identified_model_reads(robot):
    model = read_identified_model(EXAMPLE / "identified.csv")
    assert model.scenario == "geometric" and len(model.parameters) == 9


def test_a_table_that_is_not_an_identified_model_is_refused_saying_which_file_to_give(tmp_path):
    """A measurement file given as --identified gets the fix that applies to it (the file identify
    wrote), not a flag to let its columns through that no command reading it has."""
    path = tmp_path / "measured.csv"
    path.write_text("x_mm,y_mm,z_mm\n1,2,3\n")
    with pytest.raises(InputError, match=r"unknown column\(s\) 'x_mm', 'y_mm', 'z_mm'; an identified"
                                         r"-model table has the columns kind, name, value, std, "
                                         r"unit, combination; it is not a file python -m testbed "
                                         r"identify wrote"):
        read_identified_model(path)
