"""A campaign's configuration: the robot, the scenario, the planner and the validation, from TOML.

Read from TOML (``--config FILE.toml``) over the chosen named scenario and the defaults of the
sections below, overridden by command-line options, validated before any work starts (the robot
first: a model file the testbed cannot use is refused before the scenario is read on it), and
written back out resolved (``config.toml`` in the results folder, the robot's model file as an
absolute path, the scenario with the values it resolved to on the robot: the identified set, the
test pose, the loads and the cell that ran) so that the campaign can be audited and resumed. The TOML
is read straight into
the scenario's own dataclasses by :mod:`testbed.toml_io`; every default is the one those
dataclasses state.
"""

from __future__ import annotations

import dataclasses
import textwrap
from dataclasses import dataclass, field
from pathlib import Path

from testbed.errors import InputError
from testbed.scenario import Scenario, get_scenario
from testbed.scenario.cell_spec import CellSpec
from testbed.scenario.defaults import DEFAULT_SCENARIO
from testbed.scenario.scenario_on_robot import ScenarioOnRobot
from testbed.scenario.tracker_transform import tracker_table
from testbed.setting_values import check_whole, refuse
from testbed.toml_io import as_table, read_table, read_toml, write_toml_text

# The scenario's constraints and truth are top-level tables, as users write them (README, "Your own
# cell, your own tracker"), not [scenario.constraints] and [scenario.truth].
_SCENARIO_TABLES = ("constraints", "truth", "tracker", "cell", "model")
_SECTIONS = ("robot", "scenario", *_SCENARIO_TABLES, "plan", "validation", "run")
HEADER = "Resolved configuration of a calibration campaign (python -m testbed.campaign)."
# Equations per identified parameter of a plan whose m the configuration leaves out (3 a pose): 12
# poses give the KR 270's 14 parameters 2.6; a 7-axis arm's 36 need 24 poses for 2 (with 12, its
# 36 equations fit the noise exactly, and the Monte-Carlo error was 8-20 % above rho0).
_MIN_EQUATIONS_PER_PARAMETER = 2


@dataclass(frozen=True)
class RobotSection:
    """The robot calibrated.

    Attributes:
        model: Its MJCF file, a serial arm in menagerie's conventions with an ``smr`` site
            (README, "Bring your own robot"); in a TOML file relative to the file's folder, or
            absolute; "" for the KR 270 of ``assets/kuka_kr270``.
    """

    model: str = ""

    @property
    def path(self) -> Path | None:
        """The model file, or None for the default KR 270."""
        return Path(self.model) if self.model else None


@dataclass(frozen=True)
class PlanSection:
    """How the poses are planned (the counts are checked when it is built; the planner's name and
    settings, and m against the parameter set, when the campaign builds its planning problem).

    Attributes:
        planner: A planner's name (``testbed.planning.planners``).
        m: Number of poses (each measures every target of the tool), >= 1. A configuration
            that leaves it out gets 12, or more on a robot whose identified set needs more
            (:func:`default_m`).
        repeat: Plan ``m / repeat`` poses and measure each ``repeat`` times (Wu et al. Section
            3.4); divides m.
        criterion: ``rho0`` or a classical criterion's name.
        settings: The planner's budget settings over its defaults (nested tables for nested settings).
    """

    planner: str = "hybrid"
    m: int = 12
    repeat: int = 1
    criterion: str = "rho0"
    settings: dict = field(default_factory=dict)

    def __post_init__(self) -> None:
        m = check_whole("[plan] m", self.m, 1, "give the number of measurements")
        k = check_whole("[plan] repeat", self.repeat, 1, "give 1 for distinct poses")
        if m % k:
            refuse("[plan] repeat", k, f"does not divide m = {m}",
                   f"choose one of {', '.join(str(d) for d in range(1, m + 1) if m % d == 0)}")


@dataclass(frozen=True)
class ValidationSection:
    """The Monte-Carlo check of the prediction: ``trials`` trials (>= 2, for the interval), written
    ``chunk_trials`` (>= 1) at a time.

    ``accept_residuals``: identify and validate even when the residuals show an error the model
    does not contain (a study of unmodelled errors, e.g. ``[truth] gravity = true`` with
    ``[model] gravity = false``); the campaign then warns, and the report says by how much the
    prediction fails. Off, such a campaign stops at identification, as ``identify`` does.
    """

    trials: int = 1000
    chunk_trials: int = 100
    accept_residuals: bool = False

    def __post_init__(self) -> None:
        check_whole("[validation] trials", self.trials, 2,
                    "the 95 % interval of the Monte-Carlo rho0 needs at least 2 trials")
        check_whole("[validation] chunk_trials", self.chunk_trials, 1,
                    "give how many trials each chunk file holds")


@dataclass(frozen=True)
class RunSection:
    """Where and how the campaign runs.

    Attributes:
        seed: Seed of every random stream (:mod:`testbed.seeds`), a non-negative integer.
        workers: Local processes, >= 0; 0 for all cores.
        dask: Scheduler address of an existing Dask cluster, "" for local processes.
        render: Whether to render the poses offscreen.
        export: Whether to write what goes back to the robot: the measuring program.
    """

    seed: int = 0
    workers: int = 0
    dask: str = ""
    render: bool = True
    export: bool = True

    def __post_init__(self) -> None:
        check_whole("[run] seed", self.seed, 0, "give a non-negative integer")
        check_whole("[run] workers", self.workers, 0, "give the number of processes, 0 for all cores")


@dataclass(frozen=True)
class CampaignConfig:
    """Every setting of a campaign; ``scenario`` is the object the testbed's modules take."""

    robot: RobotSection = field(default_factory=RobotSection)
    scenario: Scenario = field(default_factory=lambda: get_scenario(DEFAULT_SCENARIO))
    plan: PlanSection = field(default_factory=PlanSection)
    validation: ValidationSection = field(default_factory=ValidationSection)
    run: RunSection = field(default_factory=RunSection)

    def replace(self, section: str, **changes) -> CampaignConfig:
        """The configuration with ``changes`` to the fields of one section."""
        return dataclasses.replace(self, **{section: dataclasses.replace(getattr(self, section), **changes)})

    def resolved(self) -> ScenarioOnRobot:
        """The scenario resolved on the robot (:func:`testbed.resolution.resolve`), validated.

        Raises:
            ModelFileError: the robot's model file cannot be used.
            InputError: the scenario does not fit the robot (naming the key).
        """
        from testbed.resolution import resolve
        from testbed.robot.robot_model import load_robot

        return resolve(self.scenario, load_robot(self.robot.path))


def load_config(path: str | Path | None, scenario: str | None = None,
                robot: str | Path | None = None) -> CampaignConfig:
    """The named scenario (``scenario``, else the file's ``[scenario] name``), then the file's keys.

    Args:
        path: The TOML file, or None for the defaults.
        scenario: A named scenario that replaces the file's.
        robot: A model file that replaces the file's ``[robot] model`` (relative to the working
            folder, as a command-line path is).

    Raises:
        InputError: unreadable TOML, an unknown scenario, section or key (the message lists the
            valid ones), or a value of the wrong type.
        ModelFileError: the robot's model file cannot be used (before anything is read on it).
    """
    data = {} if path is None else read_toml(path)
    table = data.get("scenario", {})
    name = scenario or (table.get("name") if isinstance(table, dict) else None) or DEFAULT_SCENARIO
    if robot is not None:
        data["robot"] = {"model": str(Path(robot).resolve())}
    config = CampaignConfig(scenario=get_scenario(name))
    folder = Path(path).parent if path else Path.cwd()
    config = merge(config, data, source=str(path) if path else "configuration", folder=folder)
    plan = data.get("plan", {})
    if "m" in plan:
        return config
    identified = config.resolved().parameters
    try:
        return config.replace("plan", m=default_m(len(identified), len(identified.space.targets)))
    except InputError as exc:
        raise InputError(f"{exc} (the default m for the {len(identified)} parameters of "
                         f"'{config.scenario.name}' on {identified.space.source.name}); set "
                         f"[plan] m") from None


def default_m(n_parameters: int, n_targets: int = 1) -> int:
    """The number of poses of a campaign that does not set it: 12 (Wu et al.'s), or more where
    12 give fewer than ``_MIN_EQUATIONS_PER_PARAMETER`` equations per identified parameter (three
    per pose and target: every pose measures each of the tool's ``n_targets``)."""
    return max(PlanSection.m, -(-_MIN_EQUATIONS_PER_PARAMETER * n_parameters // (3 * n_targets)))


def merge(config: CampaignConfig, data: dict, source: str = "configuration",
          folder: Path | None = None) -> CampaignConfig:
    """``config`` with the sections and keys of ``data`` (TOML tables) replaced, every key checked
    (its type, its range, and the scenario against the robot and the work cell).

    Args:
        folder: What a relative ``[robot] model``, ``[cell] mjcf`` or ``[tracker] transform`` is
            relative to (the TOML file's folder; default the working folder).
    """
    for section in data:
        if section not in _SECTIONS:
            raise InputError(
                f"{source}: unknown section [{section}]; valid sections are {', '.join(_SECTIONS)}"
            )
    robot = config.robot
    if "robot" in data:
        robot = read_table(robot, data["robot"], source, "robot")
        if robot.model and not Path(robot.model).is_absolute():
            robot = RobotSection(str(((folder or Path.cwd()) / robot.model).resolve()))
    scenario = config.scenario
    tables = {}
    for name in _SCENARIO_TABLES:
        if name in data:
            over = getattr(scenario, name)  # a scenario without a cell gets an empty one
            given = tracker_table(data[name], source, folder) if name == "tracker" else data[name]
            also = ("transform",) if name == "tracker" else ()  # read by tracker_table first
            table = read_table(CellSpec() if over is None else over, given, source, name,
                               also=also)
            if name == "cell" and table.mjcf and not Path(table.mjcf).is_absolute():
                table = dataclasses.replace(table, mjcf=str(((folder or Path.cwd()) / table.mjcf)
                                                            .resolve()))
            tables[name] = table
    if tables:  # at once: the scenario checks its tables together ([truth] against [tracker])
        scenario = dataclasses.replace(scenario, **tables)
    if "scenario" in data:
        scenario = read_table(scenario, data["scenario"], source, "scenario", skip=_SCENARIO_TABLES)
    sections = {name: read_table(getattr(config, name), data[name], source, name)
                for name in ("plan", "validation", "run") if name in data}
    merged = dataclasses.replace(config, robot=robot, scenario=scenario, **sections)
    if scenario is not config.scenario or robot != config.robot:
        from testbed.robot.robot_model import load_robot

        load_robot(robot.path)  # refuses a model the testbed cannot use, naming the file
        try:
            merged.resolved()
            scenario.truth.check_tracker_reach(scenario.tracker)
        except InputError as exc:
            raise InputError(f"{source}: {exc}") from None
    return merged


def config_toml(config: CampaignConfig, resolved: ScenarioOnRobot | None = None) -> str:
    """The configuration as TOML text, its scenario with the values it runs with on its robot
    (``resolved``, the campaign's resolution of it; None resolves it); :func:`load_config` reads
    it back to a configuration that resolves to the same."""
    resolved = config.resolved() if resolved is None else resolved
    scenario = resolved.as_scenario()
    tables = {"robot": as_table(config.robot),
              "scenario": as_table(scenario, skip=_SCENARIO_TABLES)}
    tables |= {name: as_table(getattr(scenario, name)) for name in _SCENARIO_TABLES
               if getattr(scenario, name) is not None}
    tables |= {name: as_table(getattr(config, name)) for name in ("plan", "validation", "run")}
    ran = textwrap.wrap(f"On {resolved.robot.mjcf_path.name} it identifies {len(resolved.parameters)} "
                        f"parameters: {', '.join(resolved.parameters.names)}.", 98,
                        break_on_hyphens=False)
    return write_toml_text(tables, "\n# ".join([HEADER, *ran]))
