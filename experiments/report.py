"""``python -m experiments.report [--out DIR]``: ``REPORT.md`` rebuilt from the CSVs and runtime.json.

Nothing here is typed in by hand but the paper's numbers (:mod:`testbed.wu2013`) and the
explanations: every measured number and every verdict on the paper's claims is computed from the
committed tables, so that the report cannot drift from them (a test rebuilds it and compares).
The output is deterministic: no clock is read.
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

import pandas as pd

from experiments.claims import claims
from experiments.common import RESULTS, markdown_table
from experiments.report_sections import (
    DIFFERENCES,
    HEADER,
    cell_section,
    criteria_section,
    differences_values,
    figures_section,
    frames_section,
    runtime_section,
    table1_section,
    table4_section,
    tables23_section,
    unmodelled_section,
)
from testbed.atomic import write_text
from testbed.cli.common import reports_errors

TABLES = ("table1_rho0", "table2_wall_time", "table3_all_cores", "table4_repetition",
          "figure1_ga", "figure2_hybrid", "criteria_comparison", "unmodelled_errors",
          "frames_and_tracker", "cell_constraints", "cell_constraints_poses", "cell_criteria")


def load(out: Path) -> dict[str, pd.DataFrame]:
    """Every table the report reads, by name (CSV files in ``out``), and ``runtime`` (the
    runner's record, empty without one)."""
    tables = {name: pd.read_csv(out / f"{name}.csv") for name in TABLES}
    runtime_path = out / "runtime.json"
    tables["runtime"] = (json.loads(runtime_path.read_text(encoding="utf-8"))
                         if runtime_path.is_file() else {})
    return tables


def build_paper_report(out: Path) -> str:
    """The text of REPORT.md from the tables in ``out`` (and runtime.json if present)."""
    t = load(out)
    runtime = t["runtime"]
    parts = [HEADER, runtime_section(runtime), "## The paper's claims, tested\n",
             markdown_table(pd.DataFrame([c.__dict__ for c in claims(t)])), "",
             table1_section(t), tables23_section(t), table4_section(t), figures_section(t),
             criteria_section(t), unmodelled_section(t), frames_section(t), cell_section(t),
             DIFFERENCES.format(**differences_values(t), trials=runtime.get("trials", "the"))]
    return "\n".join(parts).rstrip() + "\n"


def write_paper_report(out: Path | str = RESULTS) -> Path:
    """Write ``REPORT.md`` into ``out`` (atomically); returns its path."""
    out = Path(out)
    write_text(out / "REPORT.md", build_paper_report(out))
    return out / "REPORT.md"


@reports_errors
def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m experiments.report")
    parser.add_argument("--out", type=Path, default=RESULTS)
    path = write_paper_report(parser.parse_args(argv).out)
    print(f"wrote {path}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
