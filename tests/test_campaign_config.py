"""The campaign's TOML is the scenario's own dataclasses: defaults stated once, written and read back."""

from __future__ import annotations

import dataclasses
from pathlib import Path

import numpy as np
import pytest

from testbed.campaign.config import (
    DEFAULT_SCENARIO,
    CampaignConfig,
    config_toml,
    default_m,
    load_config,
    merge,
)
from testbed.campaign.planner_settings import build_planner, planner_settings
from testbed.errors import InputError
from testbed.planning.planners import PLANNERS, Repetition
from testbed.resolution import resolve
from testbed.robot.robot_model import load_robot
from testbed.scenario import SCENARIOS, Constraints, TruthSpec, get_scenario

ROOT = Path(__file__).resolve().parent.parent


def load_text(tmp_path, text: str):
    path = tmp_path / "c.toml"
    path.write_text(text)
    return load_config(path)


@pytest.mark.parametrize("name", sorted(SCENARIOS))
def test_a_named_scenario_comes_through_the_reader_unchanged(tmp_path, name):
    assert load_text(tmp_path, f"[scenario]\nname = '{name}'\n").scenario == get_scenario(name)
    scenario = get_scenario(name)
    m = default_m(len(resolve(scenario, load_robot()).parameters))  # 12 unless the set is large
    assert load_config(None, name) == CampaignConfig(scenario=scenario).replace("plan", m=m)


def test_the_default_campaign_is_the_combined_scenario():
    assert DEFAULT_SCENARIO == "combined"
    assert load_config(None).scenario == get_scenario("combined")
    assert get_scenario("combined").truth.deviating and get_scenario("combined").loaded


def test_keys_override_the_scenario_and_the_rest_keeps_its_defaults(tmp_path):
    config = load_text(tmp_path, "[scenario]\nname = 'elastostatic'\nsigma_mm = 0.02\n"
                                 "[constraints]\nmin_smr_height_mm = 400\n[truth]\noffset_std_deg = 0.1\n")
    base = get_scenario("elastostatic")
    assert config.scenario == dataclasses.replace(
        base, sigma_mm=0.02,
        constraints=dataclasses.replace(base.constraints, min_smr_height_mm=400.0),
        truth=dataclasses.replace(base.truth, offset_std_rad=float(np.deg2rad(0.1))),
    )
    assert config.scenario.truth.offset_std_rad == pytest.approx(0.1 * np.pi / 180, rel=1e-15)


@pytest.mark.parametrize(
    ("toml", "message"),
    [
        ("[truth]\noffset_std_rad = 0.001\n",
         "unknown key 'offset_std_rad' in [truth]; valid keys are deviating, length_std_mm, "
         "offset_std_deg, compliances_rad_per_Nm, gravity"),
        ("[scenario]\ntest_force_n = [0, 0, 1]\n", "unknown key 'test_force_n' in [scenario]; valid keys "
         "are name, parameters, max_force_N, loads_required, test_pose_deg, test_force_N, sigma_mm"),
        ("[scenario]\ntruth = { gravity = true }\n", "unknown key 'truth' in [scenario]"),
        ("[scenario]\ntest_pose_deg = [0, -45, '75', 0, 60, 0]\n",
         "[scenario] test_pose_deg[2] must be a finite number, got '75'"),
        ("[constraints]\nworkspace_box_mm = [[0, 0, 0], [1, 1]]\n",
         "[constraints] workspace_box_mm[1] must be a list of 3 numbers, got [1, 1]"),
        ("[truth]\ncompliances_rad_per_Nm = [1e-6, 1e-6, 1e-6, 1e-6, 1e-6, true]\n",
         "[truth] compliances_rad_per_Nm[5] must be a finite number, got True"),
        ("[plan]\nm = 12.5\n", "[plan] m must be a whole number, got 12.5"),
        ("scenario = 'combined'\n", "[scenario] must be a table of keys"),
    ],
)
def test_bad_key_or_type_is_refused_naming_it(tmp_path, toml, message):
    with pytest.raises(InputError) as error:
        load_text(tmp_path, toml)
    assert message in str(error.value) and str(tmp_path / "c.toml") in str(error.value)


def every_setting_changed() -> CampaignConfig:
    scenario = dataclasses.replace(
        get_scenario("combined"), sigma_mm=0.021, test_pose_deg=(10.0, -50.0, 80.0, 0.5, 55.0, -3.0),
        test_force_N=(1.0, -2.0, 800.0), max_force_N=2000.0, loads_required=True,
        constraints=Constraints(450.0, 900.0, 25.0, ((-500.0, -2000.0, 300.0), (2800.0, 2000.0, 2200.0)),
                                2500.0),
        truth=TruthSpec("geometric12", 0.3, 1e-3, (1e-6, 2e-6, 3e-6, 4e-6, 5e-6, 6e-6), True),
    )
    config = CampaignConfig(scenario=scenario)
    config = config.replace("plan", planner="genetic", m=10, repeat=2, criterion="D",
                            settings={"runs": 3, "evolution": {"generations": 4, "mutation": 0.25}})
    return config.replace("validation", trials=30, chunk_trials=7).replace(
        "run", seed=11, workers=1, dask="tcp://10.0.0.1:8786", render=False)


@pytest.mark.parametrize("config", [every_setting_changed()] + [
    CampaignConfig(scenario=s) for s in SCENARIOS.values()], ids=["every-setting", *SCENARIOS])
def test_written_configuration_reads_back_to_the_same_configuration(tmp_path, config):
    assert load_text(tmp_path, config_toml(config)) == config


@pytest.mark.parametrize("path", sorted(ROOT.glob("results/*/config.toml")),
                         ids=lambda p: p.parent.name)
def test_committed_campaign_configurations_still_load(tmp_path, path):
    config = load_config(path)
    named = get_scenario(config.scenario.name)
    if config.robot.model:  # another robot's example: the named selection as that robot reads it
        named = resolve(named, load_robot(config.robot.path)).as_scenario()
    assert config.scenario.parameters == named.parameters
    assert load_text(tmp_path, config_toml(config)) == config


def test_command_line_overrides_are_checked_like_the_file():
    config = merge(load_config(None), {"run": {"seed": 4}}, source="command line")
    assert config.run.seed == 4
    with pytest.raises(InputError, match="command line: \\[run\\] seed must be a whole number"):
        merge(config, {"run": {"seed": "4"}}, source="command line")


@pytest.mark.parametrize("name", [name for name, cls in PLANNERS.items() if cls is not Repetition])
def test_every_planner_reads_back_the_settings_it_writes(name):
    default = PLANNERS[name]()
    assert build_planner(name, {}) == default
    assert build_planner(name, planner_settings(default)) == default


def test_planner_setting_of_the_wrong_type_is_refused_naming_its_table():
    with pytest.raises(InputError) as error:
        build_planner("hybrid", {"evolution": {"generations": "ten"}})
    assert str(error.value) == (
        "hybrid planner: [plan.settings.evolution] generations must be a whole number, got 'ten'")
    assert build_planner("hybrid", {"starts_fraction": 1}).starts_fraction == 1.0
