"""A calibration scenario: what is identified, how experiments are loaded, where accuracy counts."""

from __future__ import annotations

from dataclasses import dataclass, field

from testbed.scenario.cell_spec import CellSpec
from testbed.scenario.consistency import check_compliances_loaded, check_masses_weighed
from testbed.scenario.constraints import Constraints
from testbed.scenario.model_spec import ModelSpec
from testbed.scenario.tracker import TrackerNoise, TrackerSpec
from testbed.scenario.truth_spec import TruthSpec
from testbed.setting_values import check_parameter_set, check_real, check_reals, refuse

__all__ = ["DEFAULT_SIGMA_MM", "TEST_POSE_DEG", "Scenario"]

TEST_POSE_DEG = (0.0, -45.0, 75.0, 0.0, 60.0, 0.0)  # q0 of docs/scenarios.md
DEFAULT_SIGMA_MM = 0.03  # the laser tracker's noise per coordinate (docs/scenarios.md)


@dataclass(frozen=True)
class Scenario:
    """A calibration scenario; the named ones are in :mod:`testbed.scenario.defaults`.

    Every field is checked when the object is built (InputError naming the key as TOML spells
    it). The numbers are the KR 270's; :func:`testbed.resolution.resolve` gives the scenario on
    any robot (a :class:`~testbed.scenario.scenario_on_robot.ScenarioOnRobot`), by the rule of
    docs/scenarios.md, "Any robot": a value left as the named scenario has it is the robot's
    (scaled to its reach or rating, its ``test`` keyframe, its identifiable set), a value set is
    used as given, and checks what needs the robot and the constraints.

    Attributes:
        name: ``geometric``, ``elastostatic`` or ``combined``.
        parameters: The identified parameter set: a named set, ``+``-union or list of names of
            the robot's, or a KR 270 set standing for its intent on another robot. The family
            ``mass`` in a union identifies the masses' error as the weight's sag shows it, at
            the joints whose compliances are identified (``paper9+elastostatic5+mass``; needs
            ``[model] gravity``).
        max_force_N: Largest vertical pulling force of an experiment (``max_force_N`` in TOML);
            0 means no loads, in [N], at most the robot's rating (the KR 270's 2650 N; scaled to
            another robot's rating when left as the named scenario's).
        loads_required: Whether every experiment is loaded (so C3 binds on all of them) or an
            unloaded experiment is allowed (C3 then binds only on loaded ones).
        test_pose_deg: The test pose q0 (Wu et al. D3), one angle per joint inside the joint
            limits, in [deg] ([mm] for a slide; another robot's ``test`` keyframe when left as
            the named scenario's). A
            singular test pose is allowed: ρ0 (Wu et al. eq. 14) needs the plan's
            information matrix invertible, not the test pose's observation matrix.
        test_force_N: Force on the SMR point at the test pose, base frame (``test_force_N`` in
            TOML), at most the rating and C2's ``max_force_N`` in magnitude, in [N].
        sigma_mm: Tracker noise per coordinate, > 0 (planning, identification and validation
            divide by it; a noise-free simulation is ``measure --sigma-mm 0``), in [mm].
        constraints: Work-cell constraints.
        truth: How the simulated robot is drawn.
        tracker: The tracker: the frame it reports in, its placement and error model
            (``[tracker]`` in TOML; docs/cell.md). Its ``range`` model replaces ``sigma_mm``.
        minimal_set: Identify the minimal identifiable set of ``parameters`` (the rank-revealing
            factorisation keeps the earlier of merging parameters and names the merges) rather
            than ``parameters`` as given, which must then hold no merged pair.
        cell: The work cell whose collisions, line of sight and SMR acceptance every pose must
            keep (``[cell]`` in TOML; :mod:`testbed.cell` checks them); None for none, as in the
            paper's scenarios.
        model: What the estimator's model holds beyond geometry and springs: the arm's weight
            (``[model]`` in TOML).
    """

    name: str
    parameters: str
    max_force_N: float
    loads_required: bool
    test_pose_deg: tuple[float, ...] = TEST_POSE_DEG
    test_force_N: tuple[float, float, float] = (0.0, 0.0, 0.0)
    sigma_mm: float = DEFAULT_SIGMA_MM
    constraints: Constraints = field(default_factory=Constraints)
    truth: TruthSpec = field(default_factory=TruthSpec)
    tracker: TrackerSpec = field(default_factory=TrackerSpec)
    minimal_set: bool = False
    cell: CellSpec | None = None
    model: ModelSpec = field(default_factory=ModelSpec)

    def __post_init__(self) -> None:
        params = check_parameter_set("[scenario] parameters", self.parameters)
        check_real("[scenario] max_force_N", self.max_force_N, 0.0, unit="N",
                   fix="give the largest pulling force, at most the robot's rating; 0 means no loads")
        if self.max_force_N == 0 and self.loads_required:
            refuse("[scenario] loads_required", True, "contradicts max_force_N = 0 (no loads)",
                   "allow loads with max_force_N > 0, or set loads_required = false")
        if params is not None:
            check_compliances_loaded(self.max_force_N, params, self.parameters,
                                     self.model.gravity)
            check_masses_weighed(params, self.parameters, self.model.gravity)
        check_reals("[scenario] test_pose_deg", self.test_pose_deg, None, "deg",
                    "give one angle per joint ([mm] for a slide)")
        check_reals("[scenario] test_force_N", self.test_force_N, 3, "N",
                    "give the force at the test pose as [fx, fy, fz]")
        check_real("[scenario] sigma_mm", self.sigma_mm, 0.0, low_open=True, unit="mm",
                   fix="give the tracker's noise per coordinate, e.g. 0.03 (a noise-free "
                       "simulation is python -m testbed measure --sigma-mm 0)")
        if self.truth.misplaces_tracker and not self.tracker.in_tracker_frame:
            refuse("[truth] registration_std_mm", self.truth.registration_std_mm,
                   "misplaces the tracker, but [tracker] frame = 'base' reads its measurements "
                   "as if it were registered exactly", "set [tracker] frame = 'tracker' (the "
                   "estimator then identifies the registration), or the registration errors to 0")

    @property
    def noise(self) -> TrackerNoise:
        """The tracker's error model: isotropic ``sigma_mm``, or the ``[tracker]`` range model."""
        return TrackerNoise.of(self.tracker, self.sigma_mm)

    @property
    def loaded(self) -> bool:
        return self.max_force_N > 0
