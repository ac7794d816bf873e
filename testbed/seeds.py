"""The random streams of a seed, named, so that every command draws the same numbers from it.

``SeedSequence(seed).spawn(5)`` in a fixed order: the simulated robot (truth), the tracker noise of
the measurements, the planner, the Monte-Carlo trials, and the targets the campaign's compensation
is checked on (a child's numbers depend on its place alone, so the fifth leaves the first four as
they are). ``measure --seed S``, ``validate --seed S``,
``python -m testbed.campaign --seed S`` and ``python -m experiments.<name> --seed S`` therefore share
their truth, the campaign's measurements and trials are those the single commands would give for
the same plan, and an experiment's planners and trials draw what the campaign's do.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from testbed.errors import InputError


@dataclass(frozen=True)
class Streams:
    """Independent child streams of one seed."""

    truth: np.random.SeedSequence
    measurement_noise: np.random.SeedSequence
    planner: np.random.SeedSequence
    monte_carlo: np.random.SeedSequence
    compensation: np.random.SeedSequence

    @property
    def planner_seed(self) -> int:
        """The planner's integer seed (planners take an int and spawn their own tasks' streams)."""
        return int(self.planner.generate_state(1)[0])


def streams(seed: int) -> Streams:
    """The named streams of a non-negative integer seed."""
    if isinstance(seed, bool) or not isinstance(seed, int | np.integer) or seed < 0:
        raise InputError(f"a seed must be a non-negative integer, got {seed!r}")
    return Streams(*np.random.SeedSequence(int(seed)).spawn(5))
