"""``simulate(scenario)``: run a scenario and return its Result.

The fixed-step methods run the compiled loop (sim/loop_nb.py) in chunks (progress, bounded
memory); the adaptive method integrates each control period with scipy's solve_ivp (DOP853, or
Radau / BDF: ``adaptive_method``) at the scenario's tolerances, the torque held. A fixed-step
run is first checked for stiffness (hydroarm.sim.stiffness: refused unless ``force``), and its
loop flags the steps whose local error estimate exceeds ``step_tolerance`` as events.
Afterwards, on the output samples only: q̈ by forward dynamics, joint and base reaction
wrenches and CoM kinematics by inverse dynamics, τ by effect (hydro_breakdown) and the energy
balance.
"""

from __future__ import annotations

import gc
import math
import time
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from hydroarm.errors import DivergenceError, NumericalError, ScenarioError
from hydroarm.model.model import PRISMATIC

#: the compiled loop's controller codes: 1 the PD/PID law, 2 the same plus ĝ(q_m) − b̂(q_m)
CONTROLLERS = {
    "none": 0,
    "pd": 1,
    "pd_gravity": 2,
    "pid": 1,
    "pid_gravity": 2,
    "computed_torque": 3,
}
#: the compiled loop's codes of the anti-windup modes
ANTI_WINDUP = {"none": 0, "conditional": 1, "back_calculation": 2}
#: what ``feedforward = ["fluid"]`` adds: these effects of hydro_breakdown (the hydrodynamic
#: torque; buoyancy is the "gravity" compensation's)
FLUID_FEEDFORWARD = ("added_mass", "added_mass_coriolis", "drag", "fluid_acceleration")
MAX_EVENTS = 1000
#: steps per compiled chunk (rounded to whole control and output periods)
CHUNK_STEPS = 20_000


#: the error a diverged run raises (kept under its earlier name)
SimulationError = DivergenceError


@dataclass
class _Prepared:
    """Everything the compiled loop takes, built once per run."""

    #: the plant's arm buffer (dynamics/arrays.py) and fluid buffer (hydro/fluid_arrays.py),
    #: and the controller's model's
    AB: np.ndarray
    FB: np.ndarray
    AB_c: np.ndarray
    FB_c: np.ndarray
    ctrl: int
    kp: np.ndarray
    kd: np.ndarray
    ki: np.ndarray
    anti_windup: int
    kb: np.ndarray
    tau_max: np.ndarray
    saturate: bool
    enc_res: np.ndarray
    q_lower: np.ndarray
    q_upper: np.ndarray
    stop_stiffness: float
    stop_damping: float
    enforce: bool


def _check_controller_model(sc) -> None:
    cm = sc.controller.model
    if cm.dof != sc.model.dof:
        raise ScenarioError(
            [
                f"controller.model: the controller's model {cm.name!r} has {cm.dof} joints but "
                f"the plant {sc.model.name!r} has {sc.model.dof} (scenario {sc.name!r})"
            ]
        )


def prepare(sc) -> _Prepared:
    """The packed plant, controller and parameters of scenario ``sc``."""
    from hydroarm.plant.api import fluid_arrays

    _check_controller_model(sc)
    model = sc.model
    P = model.packed
    AB, FB = fluid_arrays(model, sc.environment)
    AB_c, FB_c = fluid_arrays(sc.controller.model, sc.controller.environment)
    counts = int(sc.controller.encoder_counts_per_rev or 0)
    enc = np.where(P.joint_type == PRISMATIC, 0.0, 2 * math.pi / counts if counts > 0 else 0.0)
    return _Prepared(
        AB=AB,
        FB=FB,
        AB_c=AB_c,
        FB_c=FB_c,
        ctrl=_control_code(sc.controller),
        kp=np.array(sc.controller.kp, dtype=float),  # a writable copy: one kernel signature
        kd=np.array(sc.controller.kd, dtype=float),
        ki=np.array(sc.controller.ki, dtype=float),
        anti_windup=ANTI_WINDUP[sc.controller.anti_windup],
        kb=back_calculation_gains(sc.controller, sc.control_every * sc.dt),
        tau_max=np.asarray(P.tau_max, dtype=float),
        saturate=bool(sc.controller.saturate),
        enc_res=np.ascontiguousarray(enc, dtype=float),
        q_lower=np.ascontiguousarray(P.q_lower, dtype=float),
        q_upper=np.ascontiguousarray(P.q_upper, dtype=float),
        stop_stiffness=float(sc.limits.stiffness),
        stop_damping=float(sc.limits.damping),
        enforce=bool(sc.limits.enforce),
    )


def back_calculation_gains(c, period: float) -> np.ndarray:
    """(n,) the back-calculation gains 1/(Ki T_t) of controller ``c`` (rad/(N·m·s); zeros
    for the other anti-windup modes and where Ki = 0): the tracking time
    T_t = √(T_i T_d) = √(Kd/Ki) (Åström and Hägglund's rule), T_i = Kp/Ki without a
    derivative gain, and at least the control ``period`` (s) so that the discrete update
    I ← I + T_c (e + (τ_sat − τ)/(Ki T_t)) never overshoots its own correction."""
    ki = np.asarray(c.ki, dtype=float)
    if c.anti_windup != "back_calculation":
        return np.zeros_like(ki)
    kp, kd = np.asarray(c.kp, dtype=float), np.asarray(c.kd, dtype=float)
    safe = np.where(ki > 0.0, ki, 1.0)
    tracking = np.maximum(np.where(kd > 0.0, np.sqrt(kd / safe), kp / safe), period)
    return np.where(ki > 0.0, 1.0 / (safe * tracking), 0.0)


def _control_code(c) -> int:
    """The compiled loop's code of controller ``c`` (CONTROLLERS; 2 for the PD/PID law with the
    gravity feed-forward)."""
    code = CONTROLLERS[c.kind]
    return 2 if code == 1 and c.gravity_compensation else code


def _base_rows(sc, env, k0: int, k1: int) -> np.ndarray:
    """Base arrays per half step of steps k0 … k1 (one row when nothing varies in time: a
    fixed base in a steady flow without waves)."""
    from hydroarm.base_motion import FixedBase
    from hydroarm.plant.api import base_array

    steady = env is None or not env.density or (env.current_schedule is None and not env.has_waves)
    if isinstance(sc.base, FixedBase) and steady:
        return base_array(sc.base, 0.0, 1, env)
    h = np.arange(2 * (k1 - k0) + 1)
    ts = (k0 + 0.5 * h) * sc.dt
    return base_array(sc.base, ts, ts.size, env)


def _reference(sc, c0: int, c1: int) -> np.ndarray:
    """(c1 - c0, 4, n): q_r, q̇_r, q̈_r and the fluid feed-forward τ_ff at control instants
    c0 … c1-1."""
    tc = np.arange(c0, c1) * sc.control_every * sc.dt
    s = sc.trajectory.sample(tc)
    ff = fluid_feedforward(sc, tc, s.q, s.qd, s.qdd)
    return np.ascontiguousarray(np.stack([s.q, s.qd, s.qdd, ff], axis=1))


def fluid_feedforward(sc, t: np.ndarray, q: np.ndarray, qd: np.ndarray, qdd: np.ndarray):
    """(T, n) the controller's feed-forward of the fluid at the reference motion q, q̇, q̈
    (T, n) at times t (T,): with ``feedforward = ["fluid"]``, the hydrodynamic torque of the
    controller's model in its environment on the scenario's base (hydro_breakdown's
    FLUID_FEEDFORWARD effects: the drag in the current, added mass and its Coriolis and Munk
    terms, the flow's acceleration), else zeros."""
    c = sc.controller
    env = c.environment
    if "fluid" not in c.feedforward or env is None or not env.density:
        return np.zeros_like(q)
    from hydroarm.plant.breakdown import hydro_breakdown

    parts = hydro_breakdown(c.model, q, qd, qdd, env, base=sc.base, t=t, friction=False)
    return sum(getattr(parts, name) for name in FLUID_FEEDFORWARD)


def _noise(sc, rng, count: int) -> np.ndarray:
    n = sc.model.dof
    std = np.array([sc.controller.noise_q or 0.0, sc.controller.noise_qd or 0.0])
    if not std.any():
        return np.zeros((count, 2, n))
    return rng.standard_normal((count, 2, n)) * std[None, :, None]


def warm_kernels() -> None:
    """Load Numba and its registries of compiled code ahead of a run: a call of the loop's
    smallest cached kernel (≈ 1.4 s of CPU once per process; the simulate command does it
    while a figure worker reads the scenario file).

    The garbage collector is paused meanwhile: Numba's registries are many long-lived objects,
    and the collections their allocation triggers (≈ 0.2 s here) find nothing to free."""
    enabled = gc.isenabled()
    gc.disable()
    try:
        from hydroarm.sim.loop_nb import stop_torque

        z = np.zeros(1)
        stop_torque(z, z, z, z, 0.0, 0.0, np.zeros(1))
    finally:
        if enabled:
            gc.enable()


def run_fixed_step(sc, progress: Callable[[float], None] | None = None):
    """Integrate with the compiled loop; returns (t, X, TAU, STOP, events, status, k_end)."""
    from hydroarm.hydro.fluid_arrays import field_switch
    from hydroarm.sim.loop_nb import chunk_scratch, step_chunk

    p = prepare(sc)
    n = sc.model.dof
    steps, ce, oe = int(sc.steps), int(sc.control_every), int(sc.output_every)
    method = {"rk4": 0, "euler": 1}[sc.integrator]
    period = math.lcm(ce, oe)
    chunk = max(period, (CHUNK_STEPS // period) * period)
    n_out = steps // oe + 1
    OUT_X = np.full((n_out, 2 * n), np.nan)
    OUT_TAU = np.full((n_out, n), np.nan)
    OUT_STOP = np.full((n_out, n), np.nan)
    EVENTS = np.zeros((MAX_EVENTS, 3))
    flags = np.zeros((3, n), dtype=np.int64)
    x = np.concatenate([sc.q0, sc.qd0]).astype(float)
    tau_hold = np.zeros(n)
    integral = np.zeros(n)  # ∫ e dt of the PID law (rad·s), carried between chunks
    rng = np.random.default_rng(sc.controller.seed)
    n_events = 0
    status, k = 0, 0
    ctrl_env_same = sc.controller.environment is sc.environment
    scratch = None
    field, cfield = field_switch(p.FB), field_switch(p.FB_c)
    while k <= steps:
        k1 = min(k + chunk, steps + 1)
        last = min(k1, steps)
        BASE = _base_rows(sc, sc.environment, k, last)
        CBASE = BASE if ctrl_env_same else _base_rows(sc, sc.controller.environment, k, last)
        c0, c1 = k // ce, (k1 - 1) // ce + 1
        REF = _reference(sc, c0, c1)
        NOISE = _noise(sc, rng, c1 - c0)
        if scratch is None:
            scratch = chunk_scratch(n, CBASE.shape[1])
        status, k_next, n_events = step_chunk(
            p.AB, p.FB, p.AB_c, p.FB_c, x, tau_hold, k, k1, float(sc.dt), method, ce, oe,
            BASE, CBASE, REF, NOISE, p.ctrl, p.kp, p.kd, p.ki, integral, p.anti_windup, p.kb,
            p.tau_max, p.saturate, p.enc_res, p.q_lower, p.q_upper, p.stop_stiffness,
            p.stop_damping, p.enforce, OUT_X, OUT_TAU, OUT_STOP, EVENTS,
            n_events, flags, steps, c0, scratch, field, cfield, float(sc.step_tolerance),
        )  # fmt: skip
        if status != 0 or k_next >= steps:
            k = k_next
            break
        k = k_next
        if progress is not None:
            progress(k / steps)
    if progress is not None:
        progress(1.0)
    recorded = np.flatnonzero(np.isfinite(OUT_TAU[:, 0]))
    m = recorded[-1] + 1 if recorded.size else 0
    t = np.arange(m) * oe * sc.dt
    return t, OUT_X[:m], OUT_TAU[:m], OUT_STOP[:m], EVENTS[:n_events], status, k, x.copy()


def _controller_torque(
    sc, q: np.ndarray, qd: np.ndarray, ref, noise, t: float, integral: np.ndarray
) -> np.ndarray:
    """The controller's (saturated) torque at one control instant (adaptive path; the same law
    as the compiled loop). ``ref`` (4, n) as _reference's rows; ``integral`` (n,) the PID
    law's ∫ e dt, advanced here by one control period (with the controller's anti-windup)."""
    from hydroarm.plant.api import gravity_torque, inverse_dynamics

    c = sc.controller
    P = sc.model.packed
    qm, qdm = q.copy(), qd.copy()
    counts = int(c.encoder_counts_per_rev or 0)
    if counts > 0:
        res = 2 * math.pi / counts
        rev = P.joint_type != PRISMATIC
        qm[rev] = res * np.floor(qm[rev] / res + 0.5)
    qm += noise[0]
    qdm += noise[1]
    kp, kd = np.asarray(c.kp, float), np.asarray(c.kd, float)
    e, ed = ref[0] - qm, ref[1] - qdm
    if c.kind == "none":
        tau = np.zeros_like(q)
    elif c.kind == "computed_torque":
        acc = ref[2] + kp * e + kd * ed
        tau = inverse_dynamics(c.model, qm, qdm, acc, env=c.environment, base=sc.base, t=t)
    else:
        tau = kp * e + kd * ed
        tau += np.asarray(c.ki, float) * integral + ref[3]
        if c.gravity_compensation:
            from hydroarm.base_motion import FixedBase

            pose = sc.base.state(t).pose
            tau = tau + gravity_torque(c.model, qm, env=c.environment, base=FixedBase(pose))
    unclipped = tau
    saturated = np.zeros(q.shape, dtype=bool)
    if c.saturate:
        saturated = np.abs(tau) > P.tau_max
        tau = np.clip(tau, -P.tau_max, P.tau_max)
    if c.kind not in ("none", "computed_torque"):
        period = sc.control_every * sc.dt
        kb = back_calculation_gains(c, period)
        hold = saturated & (e * tau > 0.0) & (c.anti_windup == "conditional")
        integral += np.where(hold, 0.0, period * (e + kb * (tau - unclipped)))
    return tau


def run_adaptive(sc, progress: Callable[[float], None] | None = None):
    """Integrate each control period with solve_ivp (the scenario's adaptive_method: DOP853,
    or Radau / BDF for stiff joints; its rtol/atol) with the torque held; same outputs as
    run_fixed_step."""
    from scipy.integrate import solve_ivp

    from hydroarm.plant.api import forward_dynamics
    from hydroarm.sim.loop_nb import stop_torque

    _check_controller_model(sc)
    p = prepare(sc)
    n = sc.model.dof
    steps, ce, oe = int(sc.steps), int(sc.control_every), int(sc.output_every)
    dt = float(sc.dt)
    lo, hi, ks, ds = p.q_lower, p.q_upper, p.stop_stiffness, p.stop_damping
    rng = np.random.default_rng(sc.controller.seed)
    x = np.concatenate([sc.q0, sc.qd0]).astype(float)
    n_out = steps // oe + 1
    OUT_X = np.full((n_out, 2 * n), np.nan)
    OUT_TAU = np.full((n_out, n), np.nan)
    OUT_STOP = np.full((n_out, n), np.nan)
    ts_buf = np.empty(n)

    def stop(q, qd):
        if not p.enforce:
            return np.zeros(n)
        stop_torque(q, qd, lo, hi, ks, ds, ts_buf)
        return ts_buf.copy()

    status = 0
    k = 0
    tau = np.zeros(n)
    integral = np.zeros(n)
    while k <= steps:
        t = k * dt
        if k % ce == 0:
            ref = _reference(sc, k // ce, k // ce + 1)[0]
            tau = _controller_torque(sc, x[:n], x[n:], ref, _noise(sc, rng, 1)[0], t, integral)
        if k % oe == 0:
            OUT_X[k // oe] = x
            OUT_TAU[k // oe] = tau
            OUT_STOP[k // oe] = stop(x[:n], x[n:])
        if k == steps:
            break
        k_next = min(steps, (k // ce + 1) * ce, (k // oe + 1) * oe)

        def rhs(tt, y, tau=tau):
            if not np.all(np.isfinite(y)):  # a trial step of the integrator overflowed
                raise NumericalError(f"non-finite state at t = {tt} s")
            a = forward_dynamics(
                sc.model, y[:n], y[n:], tau + stop(y[:n], y[n:]), env=sc.environment,
                base=sc.base, t=tt,
            )  # fmt: skip
            return np.concatenate([y[n:], a])

        try:
            sol = solve_ivp(
                rhs, (t, k_next * dt), x, method=sc.adaptive_method, rtol=sc.rtol, atol=sc.atol
            )
        except NumericalError:  # a non-finite state or acceleration: the run diverged
            sol = None
        if sol is None or not sol.success or not np.all(np.isfinite(sol.y[:, -1])):
            status = 1
            k = k_next
            break
        x = sol.y[:, -1]
        if np.any(np.abs(x[n:]) > 1e4):
            status = 2
            k = k_next
            break
        k = k_next
        if progress is not None:
            progress(k / steps)
    recorded = np.flatnonzero(np.isfinite(OUT_TAU[:, 0]))
    m = recorded[-1] + 1 if recorded.size else 0
    t = np.arange(m) * oe * dt
    return t, OUT_X[:m], OUT_TAU[:m], OUT_STOP[:m], np.zeros((0, 3)), status, k, x.copy()


def _energy(sc, t, q, qd, tau_held, tau_stop, effects, power) -> dict[str, np.ndarray]:
    """Energy bookkeeping on a fixed base (J), docs/simulation.md "The energy balance":
    kinetic (rigid), fluid kinetic (½ q̇ᵀ M_A q̇), potential (weight and buoyancy), total,
    work_in = ∫ (τ + τ_stop)·q̇ dt, dissipated = ∫ (drag's dissipation in the relative flow +
    τ_friction·q̇) dt ≥ 0, flow_work = ∫ (the flow's power on the arm) dt and, with the Munk
    moment off, munk_work = ∫ (the removed Munk couples' power) dt, from the FluidPower
    ``power`` on the samples; total − total[0] = work_in − dissipated + flow_work (+ munk_work).
    Empty when the base moves (frame-dependent). The held controller torque's work is exact,
    Σ τ_k·(q_{k+1} − q_k), when every sample is a control instant, trapezoidal otherwise; the
    stop torque's, the losses and the flow's work are trapezoidal."""
    from hydroarm.base_motion import FixedBase
    from hydroarm.kinematics.fk import chain_frames
    from hydroarm.plant.api import mass_matrix

    if not isinstance(sc.base, FixedBase) or len(t) < 2:
        return {}
    env = sc.environment
    model = sc.model
    P = model.packed
    M_rb = mass_matrix(model, q)
    kin = 0.5 * np.einsum("ti,tij,tj->t", qd, M_rb, qd)
    fluid = np.zeros_like(kin)
    if env is not None and env.density:
        M = mass_matrix(model, q, env=env, base=sc.base, t=t)
        fluid = 0.5 * np.einsum("ti,tij,tj->t", qd, M - M_rb, qd)
    pose = sc.base.pose
    _, T = chain_frames(model, q)
    Tw = pose @ T
    g = np.asarray(env.gravity if env is not None else (0.0, 0.0, -9.81), dtype=float)
    com = np.einsum("tnij,nj->tni", Tw[..., :3, :3], P.com) + Tw[..., :3, 3]
    pot = -np.einsum("n,tna,a->t", P.mass, com, g)
    if env is not None and env.density and env.buoyancy:
        cob = np.einsum("tnij,nj->tni", Tw[..., :3, :3], P.cob) + Tw[..., :3, 3]
        pot = pot + np.einsum("n,tna,a->t", env.density * P.volume, cob, g)
    power_stop = np.einsum("ti,ti->t", tau_stop, qd)
    friction = np.broadcast_to(effects.get("friction", 0.0), qd.shape)
    power_loss = power.dissipation + np.einsum("ti,ti->t", friction, qd)

    def cumtrapz(y):
        out = np.zeros_like(y)
        out[1:] = np.cumsum(0.5 * (y[1:] + y[:-1]) * np.diff(t))
        return out

    if sc.output_every == sc.control_every:
        work_held = np.zeros_like(t)
        work_held[1:] = np.cumsum(np.einsum("ti,ti->t", tau_held[:-1], np.diff(q, axis=0)))
    else:
        work_held = cumtrapz(np.einsum("ti,ti->t", tau_held, qd))
    total = kin + fluid + pot
    out = {
        "kinetic": kin,
        "fluid_kinetic": fluid,
        "potential": pot,
        "total": total,
        "work_in": work_held + cumtrapz(power_stop),
        "dissipated": cumtrapz(power_loss),
        "flow_work": cumtrapz(power.flow),
    }
    if env is not None and env.density and env.added_mass and not env.munk_moment:
        out["munk_work"] = cumtrapz(power.munk)
    return out


def build_result(sc, t, X, TAU, STOP, EVENTS, timings: dict, status: int = 0, message: str = ""):
    """The Result of a run from its output samples (post-processing, module docstring);
    ``status`` and ``message`` as Result's (0: the run reached its end, -1: it diverged).
    A C_d correlation used above its Reynolds range warns once per segment, with the run's
    largest Re."""
    from hydroarm.hydro.drag_coefficient import one_reynolds_warning_per_segment

    with one_reynolds_warning_per_segment():
        return _build_result(sc, t, X, TAU, STOP, EVENTS, timings, status, message)


def _build_result(sc, t, X, TAU, STOP, EVENTS, timings: dict, status: int, message: str):
    from hydroarm.hydro.environment import Environment, environment_fields
    from hydroarm.plant.api import forward_dynamics, inverse_dynamics_details
    from hydroarm.plant.breakdown import breakdown_and_power
    from hydroarm.sim.events import Event
    from hydroarm.sim.loop_nb import EV_LIMIT, EV_STEP_ERROR
    from hydroarm.sim.result import UNITS, Result, limit_events

    model = sc.model
    n = model.dof
    q, qd = X[:, :n], X[:, n:]
    applied = TAU + STOP
    T = len(t)
    env = sc.environment
    if T:
        qdd = forward_dynamics(model, q, qd, applied, env=env, base=sc.base, t=t)
        d = inverse_dynamics_details(model, q, qd, qdd, env=env, base=sc.base, t=t)
        fluid = env if env is not None else Environment.vacuum()
        effects, power = breakdown_and_power(model, q, qd, qdd, fluid, base=sc.base, t=t)
        parts = effects.as_dict()
        parts.pop("total")
        ref = sc.trajectory.sample(t)
        com = (d.com_position, d.com_velocity, d.com_acceleration)
        jw, bw = d.joint_wrench_world, d.base_wrench_world
        qr, qdr, qddr = ref.q, ref.qd, ref.qdd
    else:
        qdd = np.zeros((0, n))
        parts, power = {}, None
        com = tuple(np.zeros((0, n, 3)) for _ in range(3))
        jw, bw = np.zeros((0, n, 6)), np.zeros((0, 6))
        qr = qdr = qddr = np.zeros((0, n))
    energy = _energy(sc, t, q, qd, TAU, STOP, parts, power) if T else {}
    events, entries = [], []
    for step, kind, joint in EVENTS:
        j = int(joint)
        name = model.joints[j].name
        tt = float(step) * sc.dt
        if int(kind) == EV_LIMIT:
            msg = f"joint {name} entered its position limit at t = {tt:.4f} s"
            events.append(Event(time=tt, kind="joint_limit", joint=j, message=msg))
        elif int(kind) == EV_STEP_ERROR:
            unit = "m/s" if model.joints[j].type == "prismatic" else "rad/s"
            msg = (
                f"joint {name}: the step from t = {tt:.4f} s has a local error estimate of q̇ "
                f"above step_tolerance = {sc.step_tolerance:g} {unit}: the step is too long here"
            )
            events.append(Event(time=tt, kind="step_error", joint=j, message=msg))
        else:
            entries.append((tt, j))
    P = model.packed
    # one saturation event per interval of the samples at the limit (the motor torque TAU)
    units = [UNITS[jt.type]["tau"] for jt in model.joints]
    names = [jt.name for jt in model.joints]
    events += limit_events(t, TAU, sc.tau_max, names, units, entries=entries)
    events.sort(key=lambda e: e.time)
    meta = {
        "scenario": sc.data if hasattr(sc, "data") else {},
        **environment_fields(env),
        "effort_limits": [float(x) if np.isfinite(x) else None for x in P.tau_max],
        "timings_s": timings,
        "stop_torque_peak": np.abs(STOP).max(axis=0).tolist() if T else [0.0] * n,
    }
    return Result(
        t=t,
        q=q,
        qd=qd,
        qdd=qdd,
        q_ref=qr,
        qd_ref=qdr,
        qdd_ref=qddr,
        tau=applied,
        tau_effects=parts,
        com_position=com[0],
        com_velocity=com[1],
        com_acceleration=com[2],
        joint_wrench=jw,
        base_wrench=bw,
        energy=energy,
        events=tuple(events),
        model_name=model.name,
        scenario_name=sc.name,
        joint_names=tuple(j.name for j in model.joints),
        joint_types=tuple(j.type for j in model.joints),
        meta=meta,
        status=status,
        message=message,
    )


def simulate(scenario, progress: Callable[[float], None] | None = None):
    """Run ``scenario`` (a Scenario, a built-in name or a scenario file) and return its Result:
    integrated for mode "simulate", inverse dynamics along the motion for mode "prescribed"
    (hydroarm.sim.prescribed.run_prescribed; the Result also holds the vehicle series).

    ``progress(fraction)`` is called as the run advances. A diverging run raises
    SimulationError naming the time and the state; its ``result`` holds the samples up to then
    (status -1, the same sentence as its message).
    """

    from hydroarm.sim.scenario_types import Scenario

    if isinstance(scenario, Scenario):
        sc = scenario
    else:
        from hydroarm.sim.scenario import load_scenario

        sc = load_scenario(scenario)
    if sc.mode == "prescribed":
        from hydroarm.sim.prescribed import run_prescribed

        return run_prescribed(sc, progress)
    t0 = time.perf_counter()
    if sc.integrator == "adaptive":
        t, X, TAU, STOP, EV, status, k, x = run_adaptive(sc, progress)
    else:
        if not sc.force:
            from hydroarm.sim.stiffness import check_stiffness

            check_stiffness(sc)
        t, X, TAU, STOP, EV, status, k, x = run_fixed_step(sc, progress)
    t1 = time.perf_counter()
    ok = status == 0
    if not ok:
        # the last sample may already be the diverged state: keep only finite samples
        good = np.all(np.isfinite(X), axis=1) & (np.abs(X[:, sc.model.dof :]).max(axis=1) < 1e4)
        last = np.flatnonzero(~good)
        m = last[0] if last.size else len(t)
        t, X, TAU, STOP = t[:m], X[:m], TAU[:m], STOP[:m]
    message = ""
    if not ok:
        n = sc.model.dof
        why = "a non-finite state" if status == 1 else "a joint velocity above 1e4 rad/s"
        state = ", ".join(f"{v:.4g}" for v in x[:n])
        message = (
            f"scenario {sc.name!r} diverged at t = {k * sc.dt:.4f} s ({why}; q = [{state}]); "
            f"the {len(t)} samples up to then are kept"
        )
    timings = {"integrate": t1 - t0, "postprocess": 0.0}
    result = build_result(sc, t, X, TAU, STOP, EV, timings, 0 if ok else -1, message)
    result.meta["timings_s"]["postprocess"] = time.perf_counter() - t1
    if not ok:
        raise SimulationError(message, result)
    return result
