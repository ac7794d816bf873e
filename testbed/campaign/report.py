"""The campaign report: ``report.md`` beside its figures, and a self-contained ``report.html``."""

from __future__ import annotations

import base64
import html
import json
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pandas as pd

from testbed.atomic import write_text
from testbed.campaign import figures
from testbed.campaign.summary import prediction_holds, why_it_fails
from testbed.markdown_table import markdown_table
from testbed.rendering import REPORT_WIDTH_PX
from testbed.robot.parameter_names import FRAME_NAMES
from testbed.table_io import read_csv


@dataclass(frozen=True)
class ReportInputs:
    """Everything the report shows; every number comes from the campaign's own files."""

    summary: dict
    plan: pd.DataFrame  # the experiments, in the plan.csv columns
    trials: pd.DataFrame  # Monte-Carlo trials with err_mm
    identified: pd.DataFrame  # parameter, estimate, std, unit, truth
    history: pd.DataFrame | None  # time_s, best_rho0_mm
    criteria: dict  # classical criteria of the plan, by name
    contact_sheet: Path | None
    legend: pd.DataFrame | None = None  # the snapshots' marks and what each shows


def report_inputs(folder, summary: dict, scenario) -> ReportInputs:
    """What the report of a finished campaign's folder shows: the plan, the trials, the identified
    parameters beside the truth's values (:mod:`testbed.validation.true_values`), the planner's
    convergence and the contact sheet with the legend of its marks."""
    from testbed.estimator.identified_model_file import read_identified_model
    from testbed.rendering.legend import marker_legend
    from testbed.truth.true_robot import TrueRobot
    from testbed.validation.true_values import beside_truth

    truth = TrueRobot.read_json(folder.truth, scenario.robot)
    identified = beside_truth(read_identified_model(folder.identified).to_frame(), truth, scenario)
    plan_meta = json.loads(folder.plan_json.read_text(encoding="utf-8"))
    history = None
    if plan_meta["criterion"] == "rho0":
        history = pd.DataFrame({"time_s": plan_meta["history"]["time_s"],
                                "best_rho0_mm": plan_meta["history"]["best"]})
    sheet = folder.snapshots / "contact_sheet.png"
    legend = pd.DataFrame(marker_legend(scenario.robot, scenario.cell is not None),
                          columns=["mark", "what it shows"])
    return ReportInputs(summary, read_csv(folder.plan), read_csv(folder.trials), identified,
                        history, summary["criteria"], sheet if sheet.is_file() else None, legend)


def write_report(inputs: ReportInputs, out_dir: Path) -> tuple[Path, Path]:
    """Write ``report.md``, ``figures/*.png`` and ``report.html`` into ``out_dir``."""
    s = inputs.summary
    images = {
        "errors": figures.error_histogram(
            inputs.trials, s["rho0_predicted_mm"], s["rho0_empirical_mm"], tuple(s["rho0_ci95_mm"]),
            s["error_before_mm"],
        ),
        "parameters": figures.parameters_against_truth(inputs.identified),
    }
    if inputs.history is not None and len(inputs.history):
        images["convergence"] = figures.convergence(inputs.history)
    figure_dir = out_dir / "figures"
    figure_dir.mkdir(parents=True, exist_ok=True)
    for name, data in images.items():
        _write_bytes(figure_dir / f"{name}.png", data)
    sheet = inputs.contact_sheet if inputs.contact_sheet and inputs.contact_sheet.is_file() else None

    sections = _sections(inputs)
    md = [f"# Calibration campaign — {s['scenario']} scenario", ""]
    html_parts = [f"<h1>Calibration campaign — {html.escape(s['scenario'])} scenario</h1>"]
    for title, text, table, image in sections(images, sheet):
        md += [f"## {title}", ""]
        html_parts.append(f"<h2>{html.escape(title)}</h2>")
        if text:
            md += [text, ""]
            html_parts.append(f"<p>{html.escape(text)}</p>")
        if table is not None:
            md += [markdown_table(table, _cell), ""]
            html_parts.append(table.to_html(index=False, border=0, classes="t", float_format=_fmt))
        if image is not None:
            rel, data = image
            md += [f"![{title}]({rel})", ""]
            mime, data = _compact(data)
            encoded = base64.b64encode(data).decode("ascii")
            html_parts.append(f'<img alt="{html.escape(title)}" src="data:{mime};base64,{encoded}">')
    md_path, html_path = out_dir / "report.md", out_dir / "report.html"
    write_text(md_path, "\n".join(md))
    write_text(html_path, _HTML.format(title=html.escape(s["scenario"]), body="\n".join(html_parts),
                                       width=REPORT_WIDTH_PX))
    return md_path, html_path


def _sections(inputs: ReportInputs):
    s = inputs.summary

    def build(images, sheet):
        headline, verdict = _headline(s)
        yield "Headline", verdict, headline, None
        yield "Monte-Carlo validation", (
            "Test-pose position errors of the compensated model over the trials, each with fresh "
            "tracker noise on the same simulated robot; the bar chart sets them against the error "
            "before calibration."
        ), None, ("figures/errors.png", images["errors"])
        plan = inputs.plan.copy()
        plan.insert(0, "pose", range(1, len(plan) + 1))
        yield "The plan", (
            f"{len(plan)} experiments from the {s['planner']} planner ({s['planner_evaluations']} "
            f"criterion evaluations in {s['time_plan_s']:.1f} s)."
        ), plan.round(3), None
        if sheet is not None:
            yield "Poses", (
                "Each measurement pose rendered from the MuJoCo scene (the nominal model: the "
                "pictures illustrate the poses, they measure nothing), left to right and top to "
                "bottom in the plan's order. The marks:"
            ), inputs.legend, (f"snapshots/{sheet.name}", sheet.read_bytes())
        shown = figures.in_display_units(inputs.identified).rename(columns={"std": "σ"})
        units = ", ".join(dict.fromkeys(shown["unit"]))
        yield "Identified parameters", (
            "One identification from this campaign's measurements against the simulated truth "
            "(which the estimator never saw). σ is one standard deviation of the estimate (eq. "
            f"11); the plot's bars span ±2σ. Units, in the table as in the plot: {units}."
        ), shown, ("figures/parameters.png", images["parameters"])
        registration = _registration_table(inputs.identified, s.get("merges", []))
        if registration is not None:
            yield "Registration", (
                "The robot base frame's placement in the tracker's nominal view (docs/cell.md), "
                "identified with the robot against where the simulated tracker really stood. A "
                "component that merged into a robot parameter is not seen on its own: its truth "
                "is in that parameter's (the table above compares the combinations)."
            ), registration, None
        if "convergence" in images:
            yield "Planner convergence", None, None, ("figures/convergence.png", images["convergence"])
        program = s.get("program")
        if program is not None:
            yield "Measuring tour", *_tour_section(program, sheet is not None), None
        if s.get("calibrated") is not None:
            yield "Calibrated model", _calibrated_text(s["calibrated"]), None, None
        if s.get("compensation") is not None:
            yield "Compensated commands on the true robot", *_compensation_section(s["compensation"]), None
        crit = pd.DataFrame({"criterion": list(inputs.criteria), "value": list(inputs.criteria.values())})
        yield "Classical criteria of the plan", (
            "For comparison with ρ0: the design-of-experiments criteria the literature optimises."
        ), crit, None
        timing = pd.DataFrame(
            {"stage": [k[5:-2] for k in s if k.startswith("time_")],
             "seconds": [round(s[k], 2) for k in s if k.startswith("time_")]}
        )
        yield "Timing", None, timing, None

    return build


def _headline(s: dict) -> tuple[pd.DataFrame, str]:
    """The headline table of a summary and its verdict on the prediction."""
    headline = pd.DataFrame(
        {
            "quantity": [
                "robot", "ρ0 predicted (Wu et al. eq. 14)", "ρ0 empirical (Monte-Carlo RMS)",
                "95 % interval",
                "ratio empirical / predicted", "error at the test pose before calibration",
                "error at the test pose after this campaign's calibration", "trials",
            ],
            "value": [
                Path(s["robot"]).name,
                f"{s['rho0_predicted_mm']:.5f} mm", f"{s['rho0_empirical_mm']:.5f} mm",
                f"[{s['rho0_ci95_mm'][0]:.5f}, {s['rho0_ci95_mm'][1]:.5f}] mm",
                f"{s['rho0_ratio']:.4f}", f"{s['error_before_mm']:.4f} mm",
                f"{s['error_after_mm']:.5f} mm", f"{s['trials']}",
            ],
        }
    )
    verdict = (
        "The predicted accuracy lies inside the Monte-Carlo 95 % interval."
        if prediction_holds(s)
        else f"The predicted accuracy lies OUTSIDE the Monte-Carlo 95 % interval: the error at "
        f"the test pose is {s['rho0_ratio']:.3g} times the prediction ({s['rho0_empirical_mm']:.4g} "
        f"mm against {s['rho0_predicted_mm']:.4g} mm; {s['error_before_mm']:.4g} mm before "
        f"calibration): {why_it_fails(s)}; see the parameters below."
    )
    return headline, verdict


def _tour_section(program: dict, snapshots: bool) -> tuple[str, pd.DataFrame | None]:
    """The measuring program's paragraph with its order of visits (the plan's poses, as numbered
    in the plan table and the snapshots), or why there is none; no table."""
    if "refused" in program:
        return f"No measuring program was written: {program['refused']}.", None
    seen = "the snapshots' and the plan table's numbers" if snapshots else "the plan table's numbers"
    text = (f"program/ holds the plan as a robot program ({', '.join(program['files'])}): its poses "
            f"in the order given last ({seen}), from home back to home, {program['method']}; every "
            f"move checked against {program['checked_in']} along its path, {program['via_points']} "
            f"via point(s) where a straight move is not free. Measuring time "
            f"{program['measuring_s']:.1f} s: moves {program['move_s']:.1f} s at "
            f"{program['velocity_percent']:g} % of the axes' speed limits (the straight-move tour "
            f"{program['straight_ptp_s']:.1f} s, lower bound {program['lower_bound_s']:.1f} s) and "
            f"{program['settle_s']:g} s settling + {program['measure_s']:g} s reading per pose; "
            f"{program['load_changes']} load change(s) by the operator, not timed.")
    order = " → ".join(map(str, program["order"]))
    return f"{text} Order of the poses: home → {order} → home.", None


def _calibrated_text(calibrated: dict) -> str:
    """What calibrated/ holds, and which format could not be written and why."""
    files = calibrated["files"]
    text = (f"calibrated/ holds the identified robot as model files ({', '.join(files)}): the "
            f"identified deviations applied to the robot's file, the MJCF's scene with the "
            f"tracker at its identified placement; they load in MuJoCo and pinocchio (python -m "
            f"testbed export-model writes them from any identified.csv). Their joint values are "
            f"the model's angles, not the controller's." if files else "No calibrated model "
            "files were written.")
    for note in calibrated.get("notes", ()):
        text += f" The file's {note}."
    refused = "; ".join(f"{kind}: {why}" for kind, why in calibrated["refused"].items())
    return f"{text} Not written: {refused}." if refused else text


def _compensation_section(c: dict) -> tuple[str, pd.DataFrame]:
    """How far the simulated truth lands from targets under nominal and compensated commands."""
    low, high = c["predicted_interval_mm"]
    text = (f"The simulated true robot driven at the commands a nominal program sends (its joint "
            f"targets) and at the compensated ones (python -m testbed compensate on this "
            f"campaign's identified model: the controller angles that put the identified robot's "
            f"smr where the nominal model puts it at those joint targets, weight and load "
            f"included), read by the tracker in the {c['frame']} frame. The targets: the test "
            f"pose with its load (its commands in calibrated/compensated_test_pose.csv) and "
            f"{c['targets']} random unloaded joint targets ({c['reached']} reached by the "
            f"compensation). The identified covariance predicts an RMS of "
            f"{c['predicted_rms_mm']:.4f} mm for the compensated random targets, "
            f"{c['interval_probability']:.0%} interval [{low:.4f}, {high:.4f}] mm.")
    test = c["test_pose"]
    rows = [("test pose", _mm(test["nominal_mm"]), _mm(test["compensated_mm"])),
            ("random targets, RMS", _mm(c["nominal_rms_mm"]), _mm(c["compensated_rms_mm"])),
            ("random targets, largest", "", _mm(c["compensated_max_mm"]))]
    return text, pd.DataFrame(rows, columns=["where", "nominal commands", "compensated commands"])


def _mm(value) -> str:
    return "not reached" if value is None else f"{value:.4f} mm"


def _registration_table(identified: pd.DataFrame, merges) -> pd.DataFrame | None:
    """The six base-frame components found against the truth (rotations in [deg]), or None when
    the campaign identified none of them."""
    rows = []
    for name in FRAME_NAMES:
        merged = [line for line in merges if line.startswith(f"{name} merges into")]
        found = identified[identified["parameter"] == name]
        if found.empty:
            rows.append((name.rsplit("_", 1)[0], merged[0] if merged else "not identified", "",
                         "", ""))
            continue
        scale = 1.0 if name.endswith("_mm") else float(np.rad2deg(1.0))
        estimate, std, truth = (float(found[c].iloc[0]) * scale for c in ("estimate", "std", "truth"))
        rows.append((name.rsplit("_", 1)[0], f"{estimate:.4f} ± {2 * std:.4f}", f"{truth:.4f}",
                     f"{estimate - truth:+.4f}", "mm" if scale == 1.0 else "deg"))
    if all(name not in set(identified["parameter"]) for name in FRAME_NAMES):
        return None
    return pd.DataFrame(rows, columns=["component", "found (±2σ)", "truth", "found − truth", "unit"])


def _compact(png: bytes) -> tuple[str, bytes]:
    """Large renders go into the HTML as JPEG (a tenth of the size); plots stay PNG."""
    if len(png) < 400_000:
        return "image/png", png
    import cv2
    import numpy as np

    image = cv2.imdecode(np.frombuffer(png, np.uint8), cv2.IMREAD_COLOR)
    ok, jpeg = cv2.imencode(".jpg", image, [cv2.IMWRITE_JPEG_QUALITY, 85])
    return ("image/jpeg", jpeg.tobytes()) if ok else ("image/png", png)


def _fmt(value: float) -> str:
    return f"{value:.6g}"


def _cell(value) -> str:
    return _fmt(value) if isinstance(value, float) else str(value)


def _write_bytes(path: Path, data: bytes) -> None:
    from testbed.atomic import atomic_path

    with atomic_path(path) as tmp:
        tmp.write_bytes(data)


_HTML = """<!DOCTYPE html>
<html lang="en"><head><meta charset="utf-8">
<title>Calibration campaign — {title}</title>
<style>
body {{ font-family: system-ui, sans-serif; max-width: {width}px; margin: 2em auto; color: #222; }}
table.t {{ border-collapse: collapse; font-size: 0.9em; }}
table.t td, table.t th {{ padding: 0.2em 0.7em; border-bottom: 1px solid #ddd; text-align: right; }}
img {{ max-width: 100%; }}
</style></head>
<body>
{body}
</body></html>
"""
