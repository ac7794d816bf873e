"""Beyond the paper: ρ0 and the Monte-Carlo error when the truth carries errors the model does not.

ρ0 is a prediction of the model: it assumes the identified parameters are the only errors. Here
the simulated truth is given more, and the plans are judged again by Monte-Carlo at the test pose.
With the paper's weightless model (``model_gravity`` = no):

- ``as modelled``: the scenario's own truth without gravity (the deviations lie in the
  identified set);
- ``gravity``: the links weigh (with the cell's 5 kg tool and the A2 compensator), and the
  compliant joints sag under that weight;
- ``unidentified deviations``: all twelve geometric parameters (``geometric12``) deviate, not
  only the identified ones (d1, d6, theta1 and, for the elastostatic scenario, all of them lie
  outside its set);
- ``both``.

With the arm's weight in the model too (``model_gravity`` = yes, ``[model] gravity``: the nominal
masses, tool and compensator), in the scenarios whose compliances are identified:

- ``as modelled``: the truth weighs what the model says;
- ``masses +10 %``, ``masses -10 %``: the truth's links and tool weigh 10 % more or less than the
  model's nominal masses (the compensator, a spring, keeps its law;
  :class:`~testbed.truth.gravity_loads.GravityLoads`).

Each of these is run twice (``model_masses``): with the masses ``assumed`` (the nominal ones, the
scenario's parameters as they are) and with the masses ``identified`` (the family ``mass`` added
to the parameters: each identified compliance's ``k_mass``, the weight's sag beyond the nominal
masses, :mod:`~testbed.estimator.arm_weight`), planned for and identified with them.

The ``cell`` scenario (the real measurement chain, gravity on in its truth and model) is judged
both ways: with its model weightless against its truth without and with gravity, and as it is.

For each scenario and model, two plans of m = 12 are made for that model: the ρ0 plan (hybrid)
and the D-optimal plan (GA), so that it shows whether the ranking survives the unmodelled errors.
The predicted ρ0 does not move with the truth (it knows nothing of it); ``mc_bias_mm`` shows the
part of the error noise cannot explain, ``mc_inside`` whether the prediction lies in the
Monte-Carlo 95 % interval.

Writes ``unmodelled_errors`` (CSV + Markdown).
"""

from __future__ import annotations

import dataclasses

import pandas as pd

from experiments.common import (
    draw_truth,
    entry_point,
    monte_carlo,
    on_kr270,
    paper_planner,
    write_table,
)

M = 12
QUICK_M = {"cell": 12}  # --quick: 6 poses, but the cell's 22 parameters need at least 8
PLANS = (("rho0", "hybrid"), ("d_optimality", "genetic"))
OUTSIDE = "geometric12"
MASS_ERROR = 0.10  # the truth's masses off by ±10 %
UNMODELLED = ("as modelled", "gravity", "unidentified deviations", "both")
MASSES = ("as modelled", f"masses +{100 * MASS_ERROR:.0f} %", f"masses -{100 * MASS_ERROR:.0f} %")
# each truth as a change of the scenario's: its TruthSpec fields and its mass scale; a truth's
# gravity is the model's unless the change says otherwise
TRUTHS = {
    "as modelled": {},
    "gravity": {"gravity": True},
    "unidentified deviations": {"deviating": OUTSIDE},
    "both": {"gravity": True, "deviating": OUTSIDE},
    MASSES[1]: {"mass_scale": 1.0 + MASS_ERROR},
    MASSES[2]: {"mass_scale": 1.0 - MASS_ERROR},
}
ASSUMED, IDENTIFIED = "assumed", "identified"  # the model's masses: nominal, or their sag fitted
# (scenario, whether its model weighs, the truths its plans are judged against, its masses)
STUDIES = (
    ("geometric", False, UNMODELLED, ASSUMED),
    ("elastostatic", False, UNMODELLED, ASSUMED),
    ("combined", False, UNMODELLED, ASSUMED),
    ("cell", False, UNMODELLED[:2], ASSUMED),
    ("elastostatic", True, MASSES, ASSUMED),
    ("combined", True, MASSES, ASSUMED),
    ("cell", True, MASSES, ASSUMED),
    ("elastostatic", True, MASSES, IDENTIFIED),
    ("combined", True, MASSES, IDENTIFIED),
    ("cell", True, MASSES, IDENTIFIED),
)


def with_model_gravity(scenario, gravity: bool, masses: str = ASSUMED):
    """The scenario with ``[model] gravity`` set (its truth's gravity, by default, the same) and,
    with the masses ``identified``, the family ``mass`` in its parameters."""
    parameters = scenario.parameters + ("+mass" if masses == IDENTIFIED else "")
    return dataclasses.replace(scenario, parameters=parameters,
                               model=dataclasses.replace(scenario.model, gravity=gravity),
                               truth=dataclasses.replace(scenario.truth, gravity=gravity))


def judged_truth(scenario, truth_name: str, seed: int):
    """The simulated robot of one truth of :data:`TRUTHS`, drawn from the scenario's seed."""
    change = dict(TRUTHS[truth_name])
    mass_scale = change.pop("mass_scale", 1.0)
    drawn = dataclasses.replace(scenario, truth=dataclasses.replace(scenario.truth, **change))
    return draw_truth(on_kr270(drawn), seed, mass_scale)


def study_rows(scenario_name: str, model_gravity: bool, truths, masses: str, options,
               executor) -> list[dict]:
    """The rows of one scenario and model: each plan judged against each truth."""
    from testbed.planning.problem import PlanningProblem
    from testbed.scenario import get_scenario

    scenario = with_model_gravity(get_scenario(scenario_name), model_gravity, masses)
    on_robot = on_kr270(scenario)
    # --quick: and at least one pose more than the parameters need (paper9+elastostatic5+mass: 8)
    m = max(QUICK_M.get(scenario_name, 6), -(-len(on_robot.parameters) // 3) + 1) \
        if options.quick else M
    rows = []
    for criterion, planner_name in PLANS:
        plan = paper_planner(planner_name, options.quick).plan(
            PlanningProblem(on_robot, m, criterion), options.planner_seed, executor)
        for truth_name in truths:
            rows.append({
                "scenario": scenario_name, "m": m, "model_gravity": model_gravity,
                "model_masses": masses, "criterion": criterion, "planner": planner_name, "truth": truth_name,
                "rho0_mm": plan.rho0_mm,
                **monte_carlo(plan.experiments, on_robot,
                              judged_truth(scenario, truth_name, options.seed), options),
            })
            print(f"  {scenario_name:<12} {'weighs' if model_gravity else 'weightless':<10} "
                  f"{masses:<10} {criterion:<12} {truth_name:<24} rho0 {plan.rho0_mm:.5f} mm, MC "
                  f"{rows[-1]['mc_rho0_mm']:.5f} mm", flush=True)
    return rows


def run(options) -> list[str]:
    with options.executor() as executor:
        rows = [row for scenario_name, model_gravity, truths, masses in STUDIES
                for row in study_rows(scenario_name, model_gravity, truths, masses, options,
                                      executor)]
    frame = pd.DataFrame(rows)
    frame["mc_inside"] = (frame.mc_ci_low_mm <= frame.rho0_mm) & (frame.rho0_mm
                                                                  <= frame.mc_ci_high_mm)
    keys = ["scenario", "model_gravity", "model_masses", "criterion"]
    modelled = frame[frame.truth == "as modelled"].set_index(keys)["mc_rho0_mm"]
    frame["mc_vs_as_modelled"] = frame.mc_rho0_mm / frame.set_index(keys).index.map(
        modelled).to_numpy() - 1.0
    return write_table(options.out, "unmodelled_errors", frame,
                       "rho0 and the Monte-Carlo error under errors the model does not carry")


main = entry_point("unmodelled_errors", __doc__, run)

if __name__ == "__main__":
    raise SystemExit(main())
