"""The optional peer (FIGAROH): skipped with its install message where it is absent, its report
section and claims built from its committed tables; none of it needs FIGAROH."""

from __future__ import annotations

import json
import shutil
import sys

import pandas as pd
import pytest

from experiments import peer_report, report
from experiments.claims import FAILS, HOLDS, claims
from experiments.common import RESULTS

INSTALL = "pip install --no-deps figaroh==1.0.2"


@pytest.fixture
def without_figaroh(monkeypatch):
    """FIGAROH and its solvers made unimportable, whether or not this venv holds them."""
    for name in ("figaroh", "picos", "cvxopt"):
        monkeypatch.setitem(sys.modules, name, None)


def _tables(out):
    """The committed tables (and the manifest that knows them) copied into ``out``: what the
    report reads, without the figures and the real-style session."""
    out.mkdir()
    for path in [*RESULTS.glob("*.csv"), RESULTS / "manifest.json"]:
        shutil.copy(path, out)
    return out


def test_peer_alone_without_figaroh_refuses_with_the_install_recipe(without_figaroh, tmp_path,
                                                                    capsys):
    from experiments.peer_figaroh import main

    out = tmp_path / "peer"
    assert main(["--quick", "--out", str(out)]) == 2
    err = capsys.readouterr().err
    assert INSTALL in err and "nothing was written" in err and "Optional peer: FIGAROH" in err
    assert not list(out.glob("peer_figaroh_*"))


def test_study_skips_the_peer_without_figaroh_and_records_why(without_figaroh, tmp_path, capsys):
    from experiments.__main__ import main as run_all

    out = _tables(tmp_path / "paper")
    before = {p.name: p.read_bytes() for p in out.glob("peer_figaroh_*")}
    assert run_all(["--out", str(out), "--only", "peer_figaroh"]) == 0
    assert "peer_figaroh: skipped: FIGAROH" in capsys.readouterr().out
    runtime = json.loads((out / "runtime.json").read_text(encoding="utf-8"))
    assert INSTALL in runtime["skipped"]["peer_figaroh"]
    assert {p.name: p.read_bytes() for p in out.glob("peer_figaroh_*")} == before  # kept as it was


def test_report_without_the_peers_tables_says_how_to_run_it_and_leaves_its_claims_out(tmp_path):
    out = _tables(tmp_path / "paper")
    for name in peer_report.TABLES:
        (out / f"{name}.csv").unlink()
    text = report.build_paper_report(out)
    assert "## Beyond the paper: the best-known peer, FIGAROH\n\nNot run" in text and INSTALL in text
    assert not any("FIGAROH" in c.claim for c in claims(report.load(out)))


def test_committed_peer_tables_judge_every_plan_by_its_monte_carlo_interval():
    plans = pd.read_csv(RESULTS / "peer_figaroh_plans.csv")
    inside = (plans.mc_ci_low_mm <= plans.rho0_mm) & (plans.rho0_mm <= plans.mc_ci_high_mm)
    assert (inside == plans.mc_inside).all()
    assert (plans.mc_rho0_mm / plans.mc_ratio - plans.rho0_mm).abs().max() < 1e-9
    hybrid = plans[plans.planner == "hybrid"].set_index(["robot", "m"]).mc_rho0_mm
    peer = plans[plans.planner != "hybrid"].dropna(subset=["mc_vs_hybrid"])
    expected = [v / hybrid[(r, m)] - 1 for r, m, v in zip(peer.robot, peer.m, peer.mc_rho0_mm,
                                                          strict=True)]
    assert peer.mc_vs_hybrid.to_numpy() == pytest.approx(expected, rel=1e-12)
    assert set(plans.robot) == set(pd.read_csv(RESULTS / "peer_figaroh_parameters.csv").robot)


def test_peer_verdicts_follow_the_tables(tmp_path):
    def verdicts(change):
        out = tmp_path / f"altered{len(list(tmp_path.iterdir()))}"
        out.mkdir()
        for name in (*report.TABLES, *peer_report.TABLES):
            shutil.copy(RESULTS / f"{name}.csv", out)
        frame = pd.read_csv(out / "peer_figaroh_plans.csv")
        change(frame)
        frame.to_csv(out / "peer_figaroh_plans.csv", index=False)
        found = {c.claim: c.verdict for c in claims(report.load(out))}
        return lambda start: next(v for k, v in found.items() if k.startswith(start))

    def peer_wins(frame):
        frame.loc[frame.planner != "hybrid", "mc_vs_hybrid"] *= -0.5  # NaN (no hybrid) stays

    def rho0_outside(frame):
        frame.loc[frame.planner != "hybrid", ["mc_inside", "mc_ratio"]] = [False, 2.0]

    plans_claim = "(beyond the paper) The hybrid's ρ0 plan"
    rho0_claim = "(this testbed) ρ0 predicts the test-pose"
    assert verdicts(peer_wins)(plans_claim) == FAILS
    assert verdicts(rho0_outside)(rho0_claim) == FAILS
    exact = verdicts(lambda f: f.__setitem__("mc_inside", True))
    assert exact(rho0_claim) == HOLDS and exact(plans_claim) == HOLDS
