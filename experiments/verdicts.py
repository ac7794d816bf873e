"""What a checked claim is: the :class:`Claim` record, its three verdicts and the shared thresholds."""

from __future__ import annotations

from dataclasses import dataclass

HOLDS, PARTLY, FAILS = "holds", "partly", "does not hold"
MC_TOLERANCE = 0.10  # empirical / predicted rho0 within 10 % for "rho0 is the real error"


@dataclass(frozen=True)
class Claim:
    """A claim of the paper (or of this study), what the tables say, and the verdict."""

    claim: str
    measured: str
    verdict: str


def pct(x: float) -> str:
    return f"{100 * x:+.1f} %"
