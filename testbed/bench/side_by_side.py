"""Timing an implementation beside its baseline in the same run, and the table that shows both.

On a machine that other work shares, two figures measured minutes apart compare the load as much
as the code. So the two are timed interleaved (A, B, A, B, …) and each keeps its best; the
times are the process's CPU time, which on a quiet core is its wall time, and the load average is
printed with them.
"""

from __future__ import annotations

import os
import time


def interleaved_best(functions, repeats: int) -> list[float]:
    """The best CPU time [s] of each function over ``repeats`` interleaved rounds, one call each
    per round (after one untimed warm-up call each)."""
    for function in functions:
        function()
    best = [float("inf")] * len(functions)
    for _ in range(repeats):
        for i, function in enumerate(functions):
            start = time.process_time()
            function()
            best[i] = min(best[i], time.process_time() - start)
    return best


def load_average() -> str:
    """The 1, 5 and 15 minute load averages and the number of cores, as ``uptime`` tells them."""
    one, five, fifteen = os.getloadavg()
    return f"load average {one:.2f}, {five:.2f}, {fifteen:.2f} on {os.cpu_count()} cores"


class Table:
    """A table printed row by row as its figures come: what, unit, figure, baseline, ratio, goal."""

    _FORMAT = "{:<72} {:>8} {:>10} {:>10} {:>7}  {}"

    def __init__(self, baseline: str):
        print(self._FORMAT.format("what", "unit", "figure", baseline, "ratio", "goal"))
        print("-" * 122)

    def row(self, what: str, unit: str, figure: float, baseline: float | None = None,
            goal: str = "", higher_is_better: bool = True, digits: str | None = None) -> None:
        """Print one row; the ratio says how many times better the figure is than the baseline.

        ``digits`` is the numbers' format (by default whole numbers from 100 up, else 2 decimals).
        """
        digits = digits or ("{:,.0f}" if figure >= 100 else "{:.2f}")
        ratio = ""
        if baseline is not None:
            ratio = f"{(figure / baseline if higher_is_better else baseline / figure):.2f}x"
        print(self._FORMAT.format(what, unit, digits.format(figure),
                                  "-" if baseline is None else digits.format(baseline), ratio,
                                  goal), flush=True)

    @staticmethod
    def note(text: str) -> None:
        """An indented line under the last row."""
        print(f"    {text}", flush=True)
