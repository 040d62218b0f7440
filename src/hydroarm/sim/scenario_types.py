"""The resolved scenario: the objects a simulation runs (Scenario, ControllerSpec, LimitSpec,
PrescribedSpec, OutputSpec) and the scenario-only trajectories (Hold,
ConstantJointAcceleration).

hydroarm.sim.scenario reads and validates scenario files (with pydantic) and builds these;
this module needs numpy and the model, motion and trajectory classes only, so that a Scenario
loads (unpickles) in a process that never reads a file: the simulate command's compute
process (hydroarm.cli.simulate_cmd).
"""

from __future__ import annotations

import copy
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np

from hydroarm.base_motion import BaseMotion
from hydroarm.model.model import Model
from hydroarm.trajectory import PiecewisePolynomial
from hydroarm.viz.sim_plots import DEFAULT_FIGURES

if TYPE_CHECKING:
    from hydroarm.hydro.environment import Environment


@dataclass(frozen=True, eq=False)
class ControllerSpec:
    """The controller, resolved.

    ``kind`` "pd" | "pd_gravity" | "pid" | "pid_gravity" | "computed_torque" | "none"; ``kp``
    (n,) N·m/rad and ``kd`` (n,) N·m·s/rad (for "computed_torque" the outer-loop gains, 1/s²
    and 1/s; zeros for "none"); ``ki`` (n,) N·m/(rad·s), the integral gains (zeros but for
    "pid" and "pid_gravity"); ``anti_windup`` of the integral at the effort limits:
    "back_calculation" (default), "conditional" (integration) or "none"; ``feedforward`` what
    the PD/PID law adds of the controller's model: "gravity" (weight and buoyancy at the
    measured position, implied by the ``_gravity`` kinds) and "fluid" (the hydrodynamic torque
    at the reference motion); ``rate_hz`` the control rate (Hz, zero-order hold); ``model``
    and ``environment`` what the controller believes (the plant's own objects when the file
    says "plant"; environment None = vacuum); ``saturate`` clip τ to the plant's effort
    limits; ``encoder_counts_per_rev`` (0 = ideal); ``noise_q`` (rad) and ``noise_qd``
    (rad/s) standard deviations of the measurement noise; ``seed`` of its random generator.
    """

    kind: str
    kp: np.ndarray
    kd: np.ndarray
    ki: np.ndarray
    rate_hz: float
    model: Model
    environment: Environment | None
    saturate: bool
    encoder_counts_per_rev: int
    noise_q: float
    noise_qd: float
    seed: int
    anti_windup: str = "back_calculation"
    feedforward: tuple[str, ...] = ()

    @property
    def gravity_compensation(self) -> bool:
        """Whether the law adds the weight and buoyancy of its model, ĝ(q_m) − b̂(q_m)."""
        return self.kind in ("pd_gravity", "pid_gravity") or "gravity" in self.feedforward

    def __eq__(self, other) -> bool:
        if not isinstance(other, ControllerSpec):
            return NotImplemented
        return (
            (self.kind, self.rate_hz, self.saturate, self.encoder_counts_per_rev)
            == (other.kind, other.rate_hz, other.saturate, other.encoder_counts_per_rev)
            and (self.noise_q, self.noise_qd, self.seed, self.anti_windup, self.feedforward)
            == (other.noise_q, other.noise_qd, other.seed, other.anti_windup, other.feedforward)
            and np.array_equal(self.kp, other.kp)
            and np.array_equal(self.kd, other.kd)
            and np.array_equal(self.ki, other.ki)
            and self.model == other.model
            and self.environment == other.environment
        )

    __hash__ = None  # type: ignore[assignment]


@dataclass(frozen=True)
class LimitSpec:
    """The joint stops: ``enforce`` them, as a spring of ``stiffness`` (N·m/rad) and a damper
    of ``damping`` (N·m·s/rad) acting beyond the model's position limits."""

    enforce: bool
    stiffness: float
    damping: float


@dataclass(frozen=True)
class PrescribedSpec:
    """Options of a prescribed-motion run (``mode = "prescribed"``): ``friction`` includes the
    joints' viscous and Coulomb friction in the torques (the model's; off = ideal joints)."""

    friction: bool = True


@dataclass(frozen=True)
class OutputSpec:
    """What a run writes: samples at ``rate_hz`` (Hz), ``plots`` (PNG): the ``figures``
    (file stems, hydroarm.viz.sim_plots.FIGURE_NAMES), ``svg`` copies, into ``directory``
    (relative to the working directory unless absolute)."""

    rate_hz: float
    plots: bool
    svg: bool
    directory: str
    figures: tuple[str, ...] = DEFAULT_FIGURES


@dataclass(frozen=True, eq=False)
class Scenario:
    """A resolved scenario: the objects a simulation needs, and ``data``, the validated file
    with every default filled in (``to_dict()`` gives a copy).

    ``duration`` and ``dt`` in s; ``integrator`` "rk4" | "euler" (semi-implicit) |
    "adaptive" (``rtol``, ``atol``, solve_ivp's ``adaptive_method``: "DOP853", or "Radau" /
    "BDF" for stiff joints); ``force`` runs a fixed-step scenario that the stiffness check
    (hydroarm.sim.stiffness) refuses, and ``step_tolerance`` (rad/s, m/s; 0: off) is the local
    error estimate of q̇ above which a fixed step is an event; ``q0`` (n,) rad (m), ``qd0``
    (n,) rad/s (m/s); ``environment`` None = vacuum. ``mode`` "simulate" (integrate under
    the controller) or "prescribed" (the trajectory and the base motion are the motion;
    inverse dynamics gives the torques, hydroarm.sim.prescribed; ``prescribed`` holds its
    options). Equality compares everything but ``source``.
    """

    name: str
    description: str
    source: str
    model: Model
    environment: Environment | None
    base: BaseMotion
    trajectory: PiecewisePolynomial
    controller: ControllerSpec
    duration: float
    dt: float
    integrator: str
    rtol: float
    atol: float
    q0: np.ndarray
    qd0: np.ndarray
    limits: LimitSpec
    output: OutputSpec
    data: dict[str, Any]
    mode: str = "simulate"
    prescribed: PrescribedSpec = PrescribedSpec()
    force: bool = False
    step_tolerance: float = 1.0e-3
    adaptive_method: str = "DOP853"

    @property
    def steps(self) -> int:
        """Number of integration steps, duration / dt."""
        return int(round(self.duration / self.dt))

    @property
    def control_every(self) -> int:
        """Steps per control period, 1 / (controller.rate_hz · dt)."""
        return int(round(1.0 / (self.controller.rate_hz * self.dt)))

    @property
    def output_every(self) -> int:
        """Steps per output sample, 1 / (output.rate_hz · dt)."""
        return int(round(1.0 / (self.output.rate_hz * self.dt)))

    @property
    def samples(self) -> int:
        """Output samples of a complete run: at steps 0, output_every, 2·output_every, …"""
        return self.steps // self.output_every + 1

    @property
    def tau_max(self) -> np.ndarray:
        """(n,) the torque limits the controller clips to (N·m or N): the plant's effort
        limits when ``controller.saturate``, else inf."""
        if self.controller.saturate:
            return np.array(self.model.packed.tau_max, dtype=float)
        return np.full(self.model.dof, np.inf)

    def to_dict(self) -> dict[str, Any]:
        """A deep copy of ``data``: plain dicts, lists, numbers, strings and booleans."""
        return copy.deepcopy(self.data)

    def to_toml(self) -> str:
        """``data`` as TOML text (``load_scenario`` of it gives an equal Scenario)."""
        import tomli_w

        return tomli_w.dumps(self.data)

    def __eq__(self, other) -> bool:
        if not isinstance(other, Scenario):
            return NotImplemented
        return (
            self.data == other.data
            and self.model == other.model
            and self.environment == other.environment
            and _base_equal(self.base, other.base)
            and _trajectory_equal(self.trajectory, other.trajectory)
            and self.controller == other.controller
            and np.array_equal(self.q0, other.q0)
            and np.array_equal(self.qd0, other.qd0)
            and self.limits == other.limits
            and self.output == other.output
            and self.mode == other.mode
            and self.prescribed == other.prescribed
        )

    __hash__ = None  # type: ignore[assignment]

    def __repr__(self) -> str:
        return (
            f"Scenario(name={self.name!r}, model={self.model.name!r}, "
            f"mode={self.mode!r}, duration={self.duration:g} s, dt={self.dt:g} s, "
            f"integrator={self.integrator!r}, controller={self.controller.kind!r})"
        )


class Hold(PiecewisePolynomial):
    """Hold the joints at ``q`` (n,) for ``duration`` s (and after): q̇ = q̈ = 0."""

    kind = "hold"

    def __init__(self, q, duration: float):
        q = np.asarray(q, dtype=float)
        c = np.zeros((1, q.size, 4))
        c[0, :, 0] = q
        super().__init__([0.0, float(duration)], c)


class ConstantJointAcceleration(PiecewisePolynomial):
    """From ``q0`` (n,) rad (m) and ``qd0`` (n,) rad/s (m/s) at t = 0, constant accelerations
    ``qdd`` (n,) rad/s² (m/s²) for ``duration`` s: q = q0 + qd0 t + qdd t²/2 (then held)."""

    kind = "constant_acceleration"

    def __init__(self, q0, qd0, qdd, duration: float):
        rows = [np.asarray(x, dtype=float) for x in (q0, qd0, qdd)]
        c = np.zeros((1, rows[0].size, 3))
        c[0, :, 0], c[0, :, 1], c[0, :, 2] = rows[0], rows[1], 0.5 * rows[2]
        super().__init__([0.0, float(duration)], c)


def _base_equal(a: BaseMotion, b: BaseMotion) -> bool:
    if type(a) is not type(b):
        return False
    da, db = vars(a), vars(b)
    return da.keys() == db.keys() and all(np.array_equal(da[k], db[k]) for k in da)


def _trajectory_equal(a, b) -> bool:
    if type(a) is not type(b):
        return False
    if isinstance(a, PiecewisePolynomial):
        return np.array_equal(a.breaks, b.breaks) and np.array_equal(
            a.piece_coefficients, b.piece_coefficients
        )
    return a == b  # pragma: no cover - every scenario trajectory is piecewise polynomial
