"""One campaign, stage by stage: truth → plan → measure → identify → validate → render → export
→ report.

A run owns its folder (:mod:`testbed.campaign.folder`) for as long as it lasts. A stage recorded
there (:mod:`testbed.campaign.record`) is not run again, so an interrupted campaign resumes where it
stopped and ends with the same numbers as an uninterrupted one (every random stream derives from
the seed alone), once the record shows that nothing it depends on has changed.

Random streams: those of :mod:`testbed.seeds`, shared with ``python -m testbed measure`` and
``validate``: the same seed gives the same truth, measurements and trials.
"""

from __future__ import annotations

import functools
import sys
import time
import tomllib
import warnings

import numpy as np

from testbed.atomic import write_csv, write_json, write_text
from testbed.campaign.config import CampaignConfig, config_toml, load_config, merge
from testbed.campaign.folder import FILES, CampaignFolder, claim
from testbed.campaign.planner_settings import build_planner, planner_settings
from testbed.campaign.record import STAGES, CampaignRecord
from testbed.campaign.summary import campaign_summary
from testbed.errors import InputError, PlausibilityWarning, TestbedError
from testbed.rendering import SNAPSHOT_SIZE
from testbed.seeds import streams
from testbed.table_io import read_csv
from testbed.toml_io import read_toml

# What a stage returns when it produced nothing it was asked for (render with no OpenGL back-end):
# it is not recorded, so --resume tries it again
_UNFINISHED = object()


class Campaign:
    """A campaign bound to its configuration and folder. Build it (a new campaign) or take it from
    its folder (:meth:`from_folder`, to resume), then :meth:`run` it.
    """

    def __init__(self, config: CampaignConfig, folder: CampaignFolder, progress: bool = False,
                 resuming: bool = False):
        from testbed.planning.problem import PlanningProblem
        from testbed.robot.robot_model import load_robot

        # everything below validates the configuration before any work starts, the robot first
        robot = load_robot(config.robot.path)
        if config.robot.model:  # the default KR 270 stays "" so the folder reads on any machine
            config = config.replace("robot", model=str(robot.mjcf_path))
        self.config = config
        self.folder = folder
        self.resuming = resuming
        self.scenario = config.resolved()  # the one resolution every stage takes
        self.robot = self.scenario.robot
        self.planner = build_planner(config.plan.planner, config.plan.settings, config.plan.repeat)
        self.problem = PlanningProblem(self.scenario, config.plan.m, config.plan.criterion)
        if config.plan.repeat > 1:
            from testbed.planning.planners.repetition import reduced_size

            reduced_size(self.problem, config.plan.repeat)
        self.progress = progress
        self.seeds = streams(config.run.seed)

    @classmethod
    def from_folder(cls, folder: CampaignFolder, run: dict | None = None,
                    progress: bool = False) -> Campaign:
        """The campaign saved in ``folder``, with its own ``config.toml``, to resume.

        Args:
            folder: An earlier campaign's folder (:func:`~testbed.campaign.folder.check_folder`).
            run: ``[run]`` keys that change how the rest runs (``workers``, ``dask``, ``render``),
                over the saved ones; ``config.toml`` keeps the saved ones.

        Raises:
            InputError: the saved configuration is unreadable or no longer valid, or a ``run`` key
                is; the message says what is wrong (and that the folder cannot be resumed).
        """
        cannot = (f"so the campaign in {folder.root} cannot be resumed: delete the folder, or "
                  f"start a new campaign with another --out")
        try:
            config = load_config(folder.config)
        except TestbedError as exc:
            raise InputError(f"{exc}; {cannot}") from exc
        if run:
            config = merge(config, {"run": run}, source="command line")
        try:
            return cls(config, folder, progress=progress, resuming=True)
        except TestbedError as exc:
            raise InputError(f"{exc}; {cannot}") from exc

    @property
    def dask(self) -> str | None:
        """The Dask scheduler's address (``[run] dask``), or None for local processes."""
        return self.config.run.dask or None

    def run(self, on_chunk=None) -> dict:
        """Run (or finish) every stage; returns the summary.

        The folder is claimed (created, locked, checked) first and stays locked until the end.

        Args:
            on_chunk: Called with the number of Monte-Carlo chunks done after each one is written.

        Raises:
            FolderInUseError: another run holds the folder.
            InputError: the folder cannot be used, or (resuming) its configuration or a finished
                stage's file changed since the stage ran.
        """
        with claim(self.folder, resume=self.resuming):
            record = self._open_record()
            stages = {"truth": self._truth, "plan": self._plan, "measure": self._measure,
                      "identify": self._identify, "validate": lambda: self._validate(record, on_chunk),
                      "render": self._render, "export": self._export}
            for name in STAGES:
                if name in record.stages:
                    continue
                self._say(f"{name} ...")
                inputs = record.inputs(name)
                start = time.perf_counter()
                details = stages[name]()
                if details is _UNFINISHED:
                    continue
                record.finish(name, time.perf_counter() - start, inputs, details or {})
            summary = campaign_summary(self.config, self.folder, self._validation, record.data)
            write_json(self.folder.summary, summary)
            self._report(summary)
        return summary

    def _open_record(self) -> CampaignRecord:
        """A new campaign's record, after its config.toml; or the resumed campaign's, checked."""
        if self.resuming:
            tables = read_toml(self.folder.config)
            if self.folder.marker.is_file():
                record = CampaignRecord.read(self.folder)
            else:  # stopped after writing config.toml, before its first record
                record = CampaignRecord.start(self.folder, tables)
            record.check(tables)
        else:
            resolved = self.config.replace("plan", settings=planner_settings(self.planner))
            text = config_toml(resolved, self.scenario)
            write_text(self.folder.config, text)
            record = CampaignRecord.start(self.folder, tomllib.loads(text))
        record.save()
        return record

    # --- stages -------------------------------------------------------------------------------

    def _truth(self):
        from testbed.truth.true_robot import TrueRobot

        truth = TrueRobot.draw(np.random.default_rng(self.seeds.truth), self.scenario.truth,
                               self.robot, self.scenario.tracker)
        truth.write_json(self.folder.truth)

    def _plan(self):
        from testbed.executors import make_executor

        progress = self._bar(f"plan ({self.config.plan.planner})")
        with make_executor(self.config.run.workers, self.dask) as executor:
            try:
                plan = self.planner.plan(self.problem, self.seeds.planner_seed, executor, progress)
            finally:
                if progress is not None:
                    progress.close()
        plan.write(self.folder.plan)
        return {"evaluations": int(plan.evaluations)}

    def _measure(self):
        measurements = self.tracker.measure(self._simulated, self._experiments(),
                                            np.random.default_rng(self.seeds.measurement_noise))
        write_csv(self.folder.measurements, measurements)

    def _identify(self):
        from testbed.estimator.identification import identify
        from testbed.estimator.identified_model import IdentifiedModel
        from testbed.estimator.identified_model_file import write_identified_model
        from testbed.estimator.registration import write_registration

        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always", PlausibilityWarning)
            result = identify(self.folder.measurements, self.scenario,
                              accept_residuals=self.config.validation.accept_residuals)
        for warning in caught:  # asked for by [validation] accept_residuals: a study
            self._note(f"warning: {warning.message}")
        model = IdentifiedModel.of(result, self.scenario, self._experiments())
        write_identified_model(self.folder.identified, model)
        if model.registration is not None:  # for [tracker] transform in the next campaign
            write_registration(self.folder.registration, model.registration)
        return {"estimate": result.estimate.tolist(), "iterations": result.iterations,
                "rms_residual_mm": result.rms_mm}

    def _validate(self, record: CampaignRecord, on_chunk):
        from testbed.executors import make_executor

        validation = self._validation
        trials, size = self.config.validation.trials, self.config.validation.chunk_trials
        chunks = [np.arange(s, min(s + size, trials)) for s in range(0, trials, size)]
        todo = self._chunks_to_do(record, chunks)
        bar = self._bar("Monte-Carlo trials", total=trials)
        if bar is not None:
            bar.update(trials - sum(len(chunks[i]) for i in todo))
        workers = self.config.run.workers
        batch = max(1, workers or 1) if self.dask is None else 8
        with make_executor(workers if len(todo) > 1 else 1, self.dask) as executor:
            for start in range(0, len(todo), batch):
                group = todo[start : start + batch]
                frames = executor.map(_run_trials, [(validation, chunks[i]) for i in group])
                for i, frame in zip(group, frames, strict=True):
                    write_csv(self.folder.chunk(i), frame)
                    record.finish_chunk(i)
                    if bar is not None:
                        bar.update(len(frame))
                    if on_chunk is not None:
                        on_chunk(len(chunks) - len(todo) + group.index(i) + start + 1)
        if bar is not None:
            bar.close()
        result = validation.summarise([read_csv(self.folder.chunk(i)) for i in range(len(chunks))])
        if not np.array_equal(result.frame["trial"].to_numpy(), np.arange(trials)):
            raise InputError(f"{self.folder.chunks} holds other trials than 0-{trials - 1}; delete "
                             f"the folder mc_chunks and --resume again")
        write_csv(self.folder.trials, result.frame)

    def _chunks_to_do(self, record: CampaignRecord, chunks: list[np.ndarray]) -> list[int]:
        """The chunks not yet done; a chunk file that does not match its record is redone, said why."""
        self.folder.chunks.mkdir(exist_ok=True)
        todo = []
        for i, trials in enumerate(chunks):
            done, problem = record.chunk_status(i, trials)
            if problem:
                self._note(f"{FILES['chunks']}/{self.folder.chunk(i).name} {problem}: redoing that "
                           f"chunk (derived data: the seed gives the same trials again)")
            if not done:
                todo.append(i)
        return todo

    def _render(self):
        if not self.config.run.render:
            return {"rendered": 0}
        from testbed.rendering.plan_snapshots import render_plan

        paths = render_plan(self._experiments(), self.folder.snapshots, self.scenario,
                            *SNAPSHOT_SIZE)
        if not paths:
            self._note("no offscreen rendering back-end: the report goes without snapshots, and "
                       "the render stage is not recorded as done: once OpenGL works, --resume "
                       "renders them (or run with --no-render)")
            return _UNFINISHED
        return {"rendered": len(paths)}

    def _export(self):
        if not self.config.run.export:
            why = "not asked for ([run] export = false, --no-export)"
            return {"program": {"refused": why}, "calibrated": {"files": [], "refused": {"all": why}}}
        from testbed.campaign.export import write_calibrated, write_program

        details = write_program(self._experiments(), self.scenario, self.folder.program)
        if "refused" in details["program"]:
            self._note(f"no measuring program: {details['program']['refused']}")
        from testbed.estimator.identified_model_file import read_identified_model

        identified = read_identified_model(self.folder.identified)  # for both, read once
        details |= write_calibrated(identified, self.folder.calibrated)
        for kind, why in details["calibrated"]["refused"].items():
            self._note(f"no calibrated {kind} model: {why}")
        from testbed.campaign.compensation_check import check_compensation

        details |= check_compensation(identified, self._validation, self._simulated,
                                      self.tracker, self.seeds.compensation,
                                      self.folder.calibrated / "compensated_test_pose.csv")
        return details

    # --- results ------------------------------------------------------------------------------

    def _report(self, summary: dict) -> None:
        from testbed.campaign.report import report_inputs, write_report

        write_report(report_inputs(self.folder, summary, self.scenario), self.folder.root)

    # --- helpers ------------------------------------------------------------------------------

    def _experiments(self):
        from testbed.pose_set import PoseSet

        return PoseSet.read_csv(self.folder.plan, self.robot)

    @functools.cached_property
    def _simulated(self):
        """The MuJoCo truth, built once from ``truth.json`` (so a resumed campaign has the same)."""
        from testbed.truth.simulated_robot import SimulatedRobot
        from testbed.truth.true_robot import TrueRobot

        return SimulatedRobot.with_cell_loads(TrueRobot.read_json(self.folder.truth, self.robot),
                                              self.robot)

    @functools.cached_property
    def tracker(self):
        """The scenario's tracker, standing where the truth put it (``truth.json``)."""
        from testbed.truth.laser_tracker import LaserTracker

        return LaserTracker.for_scenario(self.scenario, self._simulated.truth.tracker)

    @functools.cached_property
    def _validation(self):
        from testbed.validation.monte_carlo import MonteCarloValidation

        return MonteCarloValidation.prepare(self._experiments(), self.scenario, self._simulated,
                                            self.tracker, self.seeds.monte_carlo)

    def _bar(self, desc: str, total: int = 1):
        if not self.progress:
            return None
        from testbed.progress import progress_bar

        return progress_bar(desc, total, unit="trial" if total > 1 else "task")

    def _say(self, text: str) -> None:
        if self.progress:
            print(f"[campaign] {text}", flush=True)

    @staticmethod
    def _note(text: str) -> None:
        """Tell the user (always, on stderr) something the run did that they did not ask for."""
        print(f"[campaign] {text}", file=sys.stderr, flush=True)


def _run_trials(task):
    validation, indices = task
    return validation.run_trials(indices)
