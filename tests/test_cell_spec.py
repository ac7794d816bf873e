"""The [cell] table: the default cell of docs/cell.md, read and written back, and what it refuses."""

from __future__ import annotations

import dataclasses
import math

import pytest

from testbed.campaign.config import CampaignConfig, config_toml, load_config
from testbed.errors import InputError
from testbed.scenario import SCENARIOS, get_scenario
from testbed.scenario.cell_spec import DEFAULT_CELL, Box, CellSpec, Cylinder, Sphere
from testbed.scenario.tracker import TrackerSpec


def load_text(tmp_path, text: str):
    path = tmp_path / "c.toml"
    path.write_text(text)
    return load_config(path)


def test_the_cell_scenario_has_the_default_cell_of_docs_cell_md():
    cell = get_scenario("cell").cell
    assert cell == DEFAULT_CELL and cell.floor
    assert (cell.clearance_mm, cell.beam_clearance_mm) == (20.0, 10.0)
    table, fence = cell.boxes
    assert (table.centre_mm, table.half_size_mm) == ((2000.0, 1300.0, 400.0), (600.0, 400.0, 400.0))
    assert (fence.centre_mm, fence.half_size_mm) == ((-1900.0, 0.0, 1000.0), (25.0, 3000.0, 1000.0))
    # the tripod from the floor to 1350 mm under the head at 1500 mm, both of radius 150 mm
    tracker = get_scenario("cell").tracker
    assert tracker.position_mm[2] - cell.tracker_head_radius_mm == 1350.0
    assert cell.tripod_radius_mm == cell.tracker_head_radius_mm == 150.0


@pytest.mark.parametrize("name", ["geometric", "elastostatic", "combined"])
def test_the_papers_scenarios_have_no_cell_and_write_no_cell_table(name):
    assert get_scenario(name).cell is None
    assert "[cell" not in config_toml(CampaignConfig(scenario=get_scenario(name)))


def test_every_scenario_with_a_cell_comes_back_from_its_toml(tmp_path):
    for scenario in (s for s in SCENARIOS.values() if s.cell is not None):
        config = load_config(None, scenario.name).replace("plan", m=12)
        assert load_text(tmp_path, config_toml(config)) == config


def test_a_cell_of_every_kind_of_obstacle_comes_back_from_its_toml(tmp_path):
    config = load_text(tmp_path, """[scenario]\nname = 'geometric'\n[plan]\nm = 12\n[cell]
floor = false
clearance_mm = 35
cylinders = [{name = "pillar", centre_xy_mm = [0, 2500], radius_mm = 200, z_range_mm = [0, 3000]}]
spheres = [{name = "lamp", centre_mm = [1000, -1000, 2500], radius_mm = 100}]
[[cell.boxes]]
name = "pallet"
centre_mm = [1500, -1200, 100]
half_size_mm = [600, 400, 100]
rotation_deg = [0, 0, 30]
""")
    cell = config.scenario.cell
    assert cell == CellSpec(
        floor=False, clearance_mm=35.0,
        boxes=(Box("pallet", (1500.0, -1200.0, 100.0), (600.0, 400.0, 100.0),
                   (0.0, 0.0, math.radians(30))),),
        cylinders=(Cylinder("pillar", (0.0, 2500.0), 200.0, (0.0, 3000.0)),),
        spheres=(Sphere("lamp", (1000.0, -1000.0, 2500.0), 100.0),))
    assert config.scenario == dataclasses.replace(get_scenario("geometric"), cell=cell)
    assert load_text(tmp_path, config_toml(config)) == config


def test_a_relative_mjcf_path_is_the_toml_files_folders(tmp_path):
    config = load_text(tmp_path, "[scenario]\nname = 'cell'\n[plan]\nm = 12\n[cell]\nmjcf = 'my_cell.xml'\n")
    assert config.scenario.cell.mjcf == str(tmp_path / "my_cell.xml")
    assert config.scenario.cell.boxes == DEFAULT_CELL.boxes  # the keys left out keep the cell's


@pytest.mark.parametrize("table, message", [
    ("boxes = [{name = 'a', centre_mm = [0, 0, 0], half_size_mm = [1, 1, 0]}]",
     r"\[cell\] boxes\[0\]: box 'a' half_size_mm = \[1, 1, 0\] must be three numbers > 0"),
    ("boxes = [{name = 'a', centre_mm = [0, 0, 0]}]",
     r"\[cell\] boxes\[0\] has no key 'half_size_mm'; its keys are name, centre_mm, half_size_mm, "
     r"rotation_deg"),
    ("spheres = [{name = 'a', centre_mm = [0, 0, 0], radius_mm = 1, colour = 'red'}]",
     r"\[cell\] spheres\[0\] has unknown key 'colour'"),
    ("cylinders = [{name = 'a', centre_xy_mm = [0, 0], radius_mm = 1, z_range_mm = [2, 1]}]",
     r"cylinder 'a' z_range_mm = \[2, 1\] has its bottom not below its top"),
    ("spheres = [{name = '', centre_mm = [0, 0, 0], radius_mm = 1}]", r"sphere name = '' must be"),
    ("boxes = 'table'", r"\[cell\] boxes must be a list of tables, got 'table'"),
    ("boxes = [{name = 'a', centre_mm = [0, 0, 0], half_size_mm = [1, 1, 1]}]\n"
     "spheres = [{name = 'a', centre_mm = [0, 0, 0], radius_mm = 1}]",
     r"\[cell\] obstacle names = \['a'\] name more than one obstacle"),
    ("beam_clearance_mm = 0", r"\[cell\] beam_clearance_mm = 0 must be a finite number > 0"),
    ("clearance_mm = -1", r"\[cell\] clearance_mm = -1 must be a finite number >= 0"),
    ("tripod_radius_mm = -5", r"\[cell\] tripod_radius_mm = -5 must be"),
    ("floor = 1", r"\[cell\] floor must be true or false, got 1"),
    ("walls = []", r"unknown key 'walls' in \[cell\]; valid keys are floor, clearance_mm"),
])
def test_a_bad_cell_is_refused_naming_the_key(tmp_path, table, message):
    with pytest.raises(InputError, match=message):
        load_text(tmp_path, f"[scenario]\nname = 'cell'\n[plan]\nm = 12\n[cell]\n{table}\n")


@pytest.mark.parametrize("value, message", [
    ([10.0, -5.0], r"must be \[low, high\] with -90 <= low < high <= 90"),
    ([-95.0, 10.0], r"must be \[low, high\]"), ([1.0], r"must be a list of 2 finite numbers")])
def test_a_bad_elevation_range_is_refused(value, message):
    with pytest.raises(InputError, match=r"^\[tracker\] elevation_range_deg = .* " + message):
        TrackerSpec(elevation_range_deg=tuple(value))


def test_the_tracker_has_no_elevation_limit_by_default_and_reads_one_from_toml(tmp_path):
    assert TrackerSpec().elevation_range_deg is None
    config = load_text(tmp_path, "[scenario]\nname = 'cell'\n[plan]\nm = 12\n"
                                 "[tracker]\nelevation_range_deg = [-45, 80]\n")
    assert config.scenario.tracker.elevation_range_deg == (-45.0, 80.0)
