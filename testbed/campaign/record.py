"""The record of a campaign's finished stages (``campaign.json``), and what a resume checks in it.

Every stage writes its files atomically and then records itself: the time it took, a hash of its
inputs (the tables of ``config.toml`` it depends on and the files of earlier stages it reads), and
a hash of each file it wrote. A stage whose record exists is done. Before a run continues, the
record is checked against the folder: ``config.toml`` must still be the configuration the
campaign started with, and every recorded file must be the one its stage wrote; anything else is
refused, naming the stage and what changed, because finishing would mix two campaigns' numbers.

The Monte-Carlo trials are written in chunk files, each recorded with its hash, so a stage
interrupted midway loses at most the chunk it was writing. A chunk file that does not match its
record (truncated, corrupt, deleted, or written but not recorded) is redone rather than refused:
a chunk is derived data, a function of the verified plan, truth and seed alone, so redoing it
gives exactly the trials the uninterrupted run had, and no finished stage has read it yet.
"""

from __future__ import annotations

import hashlib
import json
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pandas as pd

from testbed.atomic import write_json
from testbed.campaign.folder import FILES, CampaignFolder
from testbed.errors import InputError

FORMAT = "testbed-campaign-2"
# How a campaign runs, never what it computes: these keys of config.toml may change between runs.
_FREE_KEYS = ("[run] workers", "[run] dask")


@dataclass(frozen=True)
class StageInputs:
    """What a stage depends on and what it writes.

    Attributes:
        config: Tables of ``config.toml`` (``"run.seed"`` is one key of a table).
        reads: Files of earlier stages (keys of ``FILES``).
        writes: Its own files (keys of ``FILES``; a folder stands for every file in it).
    """

    config: tuple[str, ...]
    reads: tuple[str, ...]
    writes: tuple[str, ...]


_EVERY_STAGE = ("robot", "scenario", "constraints", "truth", "run.seed")  # every number depends on them
STAGES = {
    "truth": StageInputs(_EVERY_STAGE, (), ("truth",)),
    "plan": StageInputs((*_EVERY_STAGE, "plan"), (), ("plan", "plan_json")),
    "measure": StageInputs(_EVERY_STAGE, ("plan", "truth"), ("measurements",)),
    "identify": StageInputs(_EVERY_STAGE, ("measurements",), ("identified", "registration")),
    "validate": StageInputs((*_EVERY_STAGE, "validation"), ("plan", "truth"), ("trials",)),
    "render": StageInputs((*_EVERY_STAGE, "run.render"), ("plan",), ("snapshots",)),
    "export": StageInputs((*_EVERY_STAGE, "run.export"), ("plan", "identified", "truth"),
                          ("program", "calibrated")),
}


class CampaignRecord:
    """``campaign.json`` of one folder: ``{"format", "config", "stages", "chunks"}``.

    ``config`` holds the tables of ``config.toml`` as the campaign started, ``stages`` one record
    per finished stage (``time_s``, ``inputs``, ``outputs`` and the stage's own details), and
    ``chunks`` the hash of each Monte-Carlo chunk file written so far.
    """

    def __init__(self, folder: CampaignFolder, data: dict):
        self.folder = folder
        self.data = data

    @classmethod
    def start(cls, folder: CampaignFolder, config_tables: dict) -> CampaignRecord:
        """The record of a campaign that has run no stage yet (not saved), with the hash of the
        robot's model file that ``config_tables`` name, the default KR 270's too (every stage
        reads the robot)."""
        data = {"format": FORMAT, "config": config_tables, "stages": {}, "chunks": {}}
        data["model_sha256"] = _sha256(_model_file(config_tables))
        return cls(folder, data)

    @classmethod
    def read(cls, folder: CampaignFolder) -> CampaignRecord:
        """The record saved in ``folder``.

        Raises:
            InputError: unreadable, or written by an earlier version without input hashes.
        """
        cannot = f"the campaign in {folder.root} cannot be resumed; start a new one with another --out"
        try:
            data = json.loads(folder.marker.read_text(encoding="utf-8"))
            form = data["format"]
        except (OSError, ValueError, KeyError, TypeError) as exc:
            raise InputError(f"{folder.marker} is not a campaign record ({exc}): {cannot}") from exc
        if form == FORMAT and not _well_formed(data):
            raise InputError(f"{folder.marker} is not a campaign record (a part of it is missing or "
                             f"malformed): {cannot}")
        if form != FORMAT:
            raise InputError(f"{folder.marker} is of format {form!r}, not {FORMAT!r}: written by another "
                             f"version of the testbed, it holds no hashes of the stages' inputs, so "
                             f"{cannot}")
        return cls(folder, data)

    @property
    def stages(self) -> dict:
        return self.data["stages"]

    def save(self) -> None:
        write_json(self.folder.marker, self.data)

    def check(self, config_tables: dict) -> None:
        """Refuse to continue if ``config.toml`` or a finished stage's file changed since it ran.

        Raises:
            InputError: naming the stage and the key or file that changed (the robot's model file
                too: the path in ``config.toml`` is the same, its contents are not).
        """
        model = _model_file(config_tables)
        if "model_sha256" in self.data and _sha256(model) != self.data["model_sha256"]:
            raise InputError(f"the robot's model file {model} changed after the run started (its "
                             f"hash is not the one recorded); restore it to resume, or run the new "
                             f"model as a new campaign with another --out")
        changes = _changed_keys(self.data["config"], config_tables)
        if changes:
            used = [name for name, stage in self.stages.items()
                    if _config_digest(name, config_tables) != stage["inputs"].get("config")]
            by = (f"the {', '.join(used)} stage{'s' if len(used) > 1 else ''} ran with the old "
                  f"settings" if used else "no finished stage has used them")
            raise InputError(f"{self.folder.config} was edited after the run started: "
                             f"{'; '.join(changes)} ({by}); undo the edit to resume, or run the new "
                             f"settings as a new campaign with another --out")
        for name, stage in self.stages.items():
            for file, digest in stage["outputs"].items():
                path = self.folder.root / file
                if not path.is_file():
                    what = f"{path}, written by the {name} stage, is missing"
                elif _sha256(path) != digest:
                    what = (f"{path} does not match the hash recorded by the {name} stage (it changed "
                            f"after that stage wrote it)")
                else:
                    continue
                raise InputError(f"{what}; restore it, or start a new campaign with another --out "
                                 f"(or delete {self.folder.root})")
            if self.inputs(name, config_tables) != stage["inputs"]:
                raise InputError(f"{self.folder.marker}: the {name} stage's recorded inputs do not "
                                 f"match config.toml and the files of earlier stages (was the record "
                                 f"edited?); start a new campaign with another --out")

    def inputs(self, name: str, config_tables: dict | None = None) -> dict:
        """The hashes of stage ``name``'s inputs: files as the folder holds them now, the
        configuration as ``config_tables`` (by default, the one the campaign started with).
        """
        config_tables = self.data["config"] if config_tables is None else config_tables
        return {"config": _config_digest(name, config_tables),
                "files": {FILES[key]: _sha256(getattr(self.folder, key)) for key in STAGES[name].reads}}

    def finish(self, name: str, time_s: float, inputs: dict, details: dict) -> None:
        """Record stage ``name`` as done, with the hashes of the files it wrote, and save."""
        outputs = {}
        for key in STAGES[name].writes:
            path = getattr(self.folder, key)
            files = sorted(path.iterdir()) if path.is_dir() else [path] if path.is_file() else []
            outputs |= {str(f.relative_to(self.folder.root)): _sha256(f) for f in files}
        self.stages[name] = {"time_s": time_s, "inputs": inputs, "outputs": outputs, **details}
        self.save()

    def chunk_status(self, index: int, trials: np.ndarray) -> tuple[bool, str]:
        """Whether chunk ``index`` (of the given trial indices) is done, and if a file of it exists
        that cannot be used, why (in words; "" when there is none).
        """
        path = self.folder.chunk(index)
        recorded = self.data["chunks"].get(path.name)
        if not path.is_file():
            return False, "was deleted" if recorded else ""
        if recorded is None:
            return False, "was written but not recorded (its run was stopped in between)"
        if _sha256(path) != recorded:
            return False, _chunk_damage(path, trials)
        return True, ""

    def finish_chunk(self, index: int) -> None:
        """Record chunk ``index``'s file as written, and save."""
        path = self.folder.chunk(index)
        self.data["chunks"][path.name] = _sha256(path)
        self.save()


def _well_formed(data: dict) -> bool:
    """Whether a record of this format has every part :class:`CampaignRecord` reads."""
    stages = data.get("stages")
    return (isinstance(data.get("config"), dict) and isinstance(data.get("chunks"), dict)
            and isinstance(stages, dict)
            and all(name in STAGES and isinstance(stage, dict) and isinstance(stage.get("inputs"), dict)
                    and isinstance(stage.get("outputs"), dict) for name, stage in stages.items()))


def _chunk_damage(path, trials: np.ndarray) -> str:
    """What is wrong with a chunk file whose hash does not match its record, in words."""
    try:
        frame = pd.read_csv(path)
    except ValueError as exc:  # pandas' parser errors and UnicodeDecodeError are ValueErrors
        return f"is unreadable ({exc})"
    if "trial" not in frame.columns:
        return f"has no trial column (columns {', '.join(map(str, frame.columns))})"
    if len(frame) < len(trials):
        return f"is truncated ({len(frame)} of {len(trials)} trials)"
    if not np.array_equal(frame["trial"].to_numpy(), trials):
        return f"holds trials other than {trials[0]}-{trials[-1]}"
    return "differs from the file that was written"


def _changed_keys(old: dict, new: dict) -> list[str]:
    """``"[run] seed 0 → 3"`` for every key whose value differs, FREE_KEYS aside."""
    before, after = _flatten(old), _flatten(new)
    missing = "(none)"
    return [f"{key} {before.get(key, missing)} → {after.get(key, missing)}"
            for key in sorted(before.keys() | after.keys())
            if key not in _FREE_KEYS and before.get(key, missing) != after.get(key, missing)]


def _flatten(tables: dict) -> dict:
    """``{"[plan] settings.runs": 6, ...}``: every value of the TOML tables by its key."""
    flat = {}

    def walk(prefix: str, table: dict) -> None:
        for key, value in table.items():
            if isinstance(value, dict):
                walk(f"{prefix}{key}.", value)
            else:
                flat[f"{prefix}{key}"] = value

    for section, table in tables.items():
        walk(f"[{section}] ", table)
    return flat


def _model_file(tables: dict) -> Path:
    """The robot's model file that the ``[robot]`` table names, else the default KR 270's (its
    contents are what the campaign ran with too, though ``config.toml`` keeps its path empty)."""
    from testbed.robot.robot_model import KR270_MJCF

    model = tables.get("robot", {}).get("model")
    return Path(model) if model else KR270_MJCF


def _config_digest(name: str, tables: dict) -> str:
    """The hash of the configuration that stage ``name`` depends on.

    A table the configuration lacks is left out (not hashed as empty), so that a campaign started
    before the table existed (``[robot]``: the KR 270) resumes with the digests it recorded.
    """
    return _digest({key: _lookup(tables, key) for key in STAGES[name].config
                    if key.partition(".")[0] in tables})


def _lookup(tables: dict, key: str):
    """A table (``"plan"``) or one key of a table (``"run.seed"``) of the TOML tables."""
    section, _, name = key.partition(".")
    table = tables.get(section, {})
    return table.get(name) if name else table


def _digest(value) -> str:
    return hashlib.sha256(json.dumps(value, sort_keys=True).encode()).hexdigest()


def _sha256(path) -> str:
    with open(path, "rb") as file:
        return hashlib.file_digest(file, "sha256").hexdigest()

