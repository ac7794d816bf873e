"""A campaign's folder: its files, which folders a run may use, and the claim a run holds on one.

A run claims its folder before it writes anything there: it creates the folder if needed, takes
the folder's lock (:mod:`testbed.campaign.lock`) and only then checks the folder's state again, so
that two runs started at the same moment on the same ``--out`` cannot both use it. What a run may
use: a new campaign needs a missing or empty folder; ``--resume`` needs an earlier campaign's.
"""

from __future__ import annotations

import contextlib
import re
from dataclasses import dataclass
from pathlib import Path

from testbed.campaign.lock import LOCK_FILE, check_unlocked, folder_lock
from testbed.errors import InputError

_MARKER = "campaign.json"
FILES = {
    "marker": _MARKER, "lock": LOCK_FILE, "config": "config.toml", "truth": "truth.json",
    "plan": "plan.csv", "plan_json": "plan.json", "measurements": "measurements.csv",
    "identified": "identified.csv", "registration": "registration.txt", "chunks": "mc_chunks",
    "trials": "mc_trials.csv",
    "summary": "summary.json", "snapshots": "snapshots", "program": "program",
    "calibrated": "calibrated",
}
# A file a killed run was writing (testbed.atomic's temporary name); never a result.
_PARTIAL = re.compile(r"^\..+\.tmp$")


@dataclass(frozen=True)
class CampaignFolder:
    """The files of one campaign: ``folder.plan`` is the path of ``plan.csv``, and so on (``FILES``)."""

    root: Path

    def __getattr__(self, name: str) -> Path:
        if name in FILES:
            return self.root / FILES[name]
        raise AttributeError(name)

    def chunk(self, index: int) -> Path:
        """The file of Monte-Carlo chunk ``index``."""
        return self.chunks / f"trials_{index:05d}.csv"

    def state(self) -> str:
        """What the folder holds: ``absent``, ``file``, ``empty``, ``started``, ``campaign`` or ``foreign``.

        ``campaign``: a stage record (``campaign.json``). ``started``: the lock and config.toml
        only, a run stopped before its record. ``empty``: nothing, or the lock only (a run stopped
        before it wrote config.toml). ``foreign``: anything else, not a campaign's folder. Files a
        killed run left half-written do not count.
        """
        if not self.root.exists():
            return "absent"
        if not self.root.is_dir():
            return "file"
        names = {p.name for p in self.root.iterdir() if not _PARTIAL.match(p.name)}
        if _MARKER in names:
            return "campaign"
        if names <= {LOCK_FILE}:
            return "empty"
        return "started" if names == {LOCK_FILE, FILES["config"]} else "foreign"


def check_folder(out_dir: Path, resume: bool) -> CampaignFolder:
    """Refuse a folder the campaign cannot use, before any work starts; nothing is written.

    Raises:
        InputError: the folder is not a campaign's (or, without ``resume``, is one); the message
            says why and what to do.
        FolderInUseError: another run holds the folder.
    """
    folder = CampaignFolder(Path(out_dir))
    state = folder.state()
    if state in ("empty", "started", "campaign"):
        check_unlocked(folder.root)
    reason = _refusal(folder, state, resume)
    if reason:
        raise InputError(reason)
    return folder


@contextlib.contextmanager
def claim(folder: CampaignFolder, resume: bool):
    """Own ``folder`` for the block: create it, lock it, check it again, clear what a killed run
    left half-written.

    Raises:
        InputError, FolderInUseError: as :func:`check_folder`; also a folder that cannot be created.
    """
    check_folder(folder.root, resume)
    try:
        folder.root.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise InputError(f"cannot create the output folder {folder.root} ({exc.strerror}); "
                         f"choose another --out") from exc
    with folder_lock(folder.root):
        reason = _refusal(folder, folder.state(), resume)
        if reason:  # another run used the folder between the first check and the lock
            raise InputError(reason)
        for parent in (folder.root, folder.chunks):
            for partial in parent.glob(".*.tmp") if parent.is_dir() else ():
                partial.unlink()
        yield folder


def _refusal(folder: CampaignFolder, state: str, resume: bool) -> str | None:
    """Why a run (resumed or new) cannot use a folder in ``state``, with what to do; None if it can."""
    root = folder.root
    if resume:
        return {
            "absent": f"--resume needs the folder of an earlier campaign; {root} does not exist",
            "file": f"--resume needs the folder of an earlier campaign; {root} is a file",
            "empty": f"--resume needs the folder of an earlier campaign; {root} has no {_MARKER} "
                     f"(it is empty): start the campaign without --resume",
            "foreign": f"--resume needs the folder of an earlier campaign; {root} has no {_MARKER}",
        }.get(state)
    earlier = (f"output folder {root} exists and is an earlier campaign; nothing was overwritten: "
               f"continue it with --resume, choose another --out, or delete the folder")
    return {
        "file": f"output folder {root} is a file; nothing was overwritten: choose another --out",
        "started": earlier, "campaign": earlier,
        "foreign": f"output folder {root} exists and is not a campaign; nothing was overwritten: "
                   f"choose another --out",
    }.get(state)
