"""Prescribed motion: the joint and base motion are given, inverse dynamics gives the rest.

This is ADAMS' kinematic analysis (motions on every degree of freedom) and Simscape's
motion-input joints: a scenario with ``mode = "prescribed"`` says how the joints move (its
``[trajectory]``: any trajectory, or ``constant_acceleration`` from a start state) and how the
vehicle moves (its ``[base]``). At every output sample ``run_prescribed`` evaluates

- the joint torques τ that produce that motion (inverse dynamics, RNEA, in the scenario's
  environment, joint friction if ``prescribed.friction``) and τ by effect (hydro_breakdown,
  the parts sum to τ);
- the joint reaction wrenches, the base reaction wrench (what the arm exerts on the vehicle);
- the CM position, velocity and acceleration of every link in the world frame;
- the vehicle reference point (the vehicle frame's origin) in the world, and every link's CM
  relative to the vehicle, in the vehicle frame (``vehicle_kinematics``).

Units: s, m, m/s, m/s², rad, rad/s, rad/s², N·m, N. The run is a Result (hydroarm.sim.result)
like a simulated one: the motion as q, q̇, q̈ (and as the reference: q_ref = q), τ, τ by effect,
the world CM series and the wrenches (world axes), and, what only a prescribed run has, the
vehicle series in ``vehicle`` (saved as ``vehicle.csv`` and ``vehicle.npz``)::

    pr = run_prescribed(load_scenario("adams"))     # or hydroarm.simulate("adams")
    pr.tau, pr.com_position, pr.vehicle["com_position_vehicle"], pr.save("out/adams")
"""

from __future__ import annotations

import dataclasses
import math
import time
import warnings
from collections.abc import Callable, Mapping
from typing import TYPE_CHECKING, Any

import numpy as np

from hydroarm.base_motion import BaseMotion, ConstantAcceleration, ConstantVelocity, FixedBase
from hydroarm.errors import InputError
from hydroarm.sim.events import Event
from hydroarm.sim.result import (
    UNITS,
    VEHICLE_CSV,
    VEHICLE_NPZ,
    VEHICLE_SERIES,
    Result,
    limit_events,
)

if TYPE_CHECKING:
    from hydroarm.sim.scenario import Scenario

#: samples per inverse-dynamics batch (bounded memory, progress between batches)
CHUNK_SAMPLES = 20_000


# -------------------------------------------------------------------------------- kinematics
def base_series(base: BaseMotion, t: np.ndarray) -> dict[str, np.ndarray]:
    """The vehicle reference point (the vehicle frame's origin) at times ``t`` (T,) s, world
    frame: position (m), velocity (m/s), acceleration (m/s²), rotation (T, 3, 3) world ←
    vehicle, angular velocity (rad/s) and acceleration (rad/s²), each (T, 3)."""
    T = len(t)
    p, v, a = np.zeros((T, 3)), np.zeros((T, 3)), np.zeros((T, 3))
    w, wd = np.zeros((T, 3)), np.zeros((T, 3))
    R = np.zeros((T, 3, 3))
    for k, tk in enumerate(np.asarray(t, dtype=float)):
        st = base.state(float(tk))
        Rk = st.pose[:3, :3]
        R[k], p[k] = Rk, st.pose[:3, 3]
        w[k], v[k] = Rk @ st.velocity[:3], Rk @ st.velocity[3:]
        # the spatial acceleration holds Rᵀ(p̈ − ω × ṗ): back to the classical acceleration
        wd[k] = Rk @ st.acceleration[:3]
        a[k] = Rk @ st.acceleration[3:] + np.cross(w[k], v[k])
    return {
        "base_position": p,
        "base_velocity": v,
        "base_acceleration": a,
        "base_rotation": R,
        "base_angular_velocity": w,
        "base_angular_acceleration": wd,
    }


def vehicle_kinematics(
    base: BaseMotion, t: np.ndarray, com_p: np.ndarray, com_v: np.ndarray, com_a: np.ndarray
) -> dict[str, np.ndarray]:
    """The vehicle series (VEHICLE_SERIES) from the world CM series (T, n, 3) at ``t`` (T,).

    Relative to the vehicle, in its axes (what an observer riding the vehicle sees; the arm on
    a fixed base at the vehicle frame would move the same): with r = p − p_b and the vehicle's
    ω, ω̇, p_v = Rᵀ r, v_v = Rᵀ (v − ṗ_b − ω × r),
    a_v = Rᵀ (a − p̈_b − ω̇ × r − ω × (ω × r) − 2 ω × R v_v).
    """
    out = base_series(base, t)
    R, pb = out["base_rotation"], out["base_position"]
    vb, ab = out["base_velocity"], out["base_acceleration"]
    w = out["base_angular_velocity"][:, None, :]
    wd = out["base_angular_acceleration"][:, None, :]
    r = com_p - pb[:, None, :]
    v_rel = com_v - vb[:, None, :] - np.cross(w, r)
    a_rel = (
        com_a
        - ab[:, None, :]
        - np.cross(wd, r)
        - np.cross(w, np.cross(w, r))
        - 2.0 * np.cross(w, v_rel)
    )
    to_vehicle = "tji,tnj->tni"  # Rᵀ x per sample and link
    out["com_position_vehicle"] = np.einsum(to_vehicle, R, r)
    out["com_velocity_vehicle"] = np.einsum(to_vehicle, R, v_rel)
    out["com_acceleration_vehicle"] = np.einsum(to_vehicle, R, a_rel)
    return out


def base_from_data(d: Mapping[str, Any] | None) -> BaseMotion:
    """The BaseMotion of a scenario's resolved ``base`` table (Scenario.data["base"], as a
    Result's meta["scenario"]["base"] keeps it); None or {} is the fixed world frame."""
    from hydroarm.spatial import transform_xyz_rpy

    if not d:
        return FixedBase()
    pose = transform_xyz_rpy(d.get("xyz", (0.0, 0.0, 0.0)), d.get("rpy", (0.0, 0.0, 0.0)))
    kind = d.get("type", "fixed")
    if kind == "fixed":
        return FixedBase(pose)
    if kind == "constant_velocity":
        return ConstantVelocity(d["linear_velocity"], d["angular_velocity"], start=pose)
    if kind == "constant_acceleration":
        return ConstantAcceleration(
            d["linear_acceleration"],
            d["angular_acceleration"],
            d["linear_velocity"],
            d["angular_velocity"],
            start=pose,
        )
    raise InputError(f"unknown base type {kind!r} in the saved scenario")


# -------------------------------------------------------------------------------- the result
def __getattr__(name: str) -> Any:
    # PrescribedResult, the earlier type of a prescribed run: now a Result
    if name == "PrescribedResult":
        warnings.warn(
            "hydroarm.sim.prescribed.PrescribedResult is deprecated: a prescribed run is a "
            "hydroarm.sim.result.Result (its vehicle series in Result.vehicle)",
            DeprecationWarning,
            stacklevel=2,
        )
        return Result
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


def with_vehicle(result: Result, base: BaseMotion | None = None) -> Result:
    """``result`` with its vehicle series (Result.vehicle), computed from its world CM series
    and ``base`` (default: the base motion of the scenario saved in its meta; fixed at the
    world origin if none)."""
    if base is None:
        base = base_from_data(result.meta.get("scenario", {}).get("base"))
    vehicle = vehicle_kinematics(
        base, result.t, result.com_position, result.com_velocity, result.com_acceleration
    )
    return dataclasses.replace(result, vehicle=vehicle)


# -------------------------------------------------------------------------------- the run
def _limit_events(sc: Scenario, t: np.ndarray, q: np.ndarray) -> list[Event]:
    """One "joint_limit" event per joint whose prescribed position leaves its limits (with
    limits.enforce), at the first sample outside."""
    if not sc.limits.enforce:
        return []
    events = []
    for j, joint in enumerate(sc.model.joints):
        out = np.flatnonzero((q[:, j] < joint.lower) | (q[:, j] > joint.upper))
        if out.size:
            k = int(out[0])
            unit = "m" if joint.type == "prismatic" else "rad"
            events.append(
                Event(
                    time=float(t[k]),
                    kind="joint_limit",
                    joint=j,
                    message=(
                        f"the prescribed motion takes joint {joint.name} beyond its position "
                        f"limits [{joint.lower:.6g}, {joint.upper:.6g}] {unit} at "
                        f"t = {t[k]:.4f} s (q = {q[k, j]:.6g} {unit})"
                    ),
                )
            )
    return sorted(events, key=lambda e: e.time)


def run_prescribed(sc: Scenario, progress: Callable[[float], None] | None = None) -> Result:
    """Inverse dynamics along scenario ``sc``'s trajectory and base motion, at its output
    samples t_k = k · output_every · dt (module docstring). Any scenario works; for
    ``mode = "simulate"`` this is the torque its reference motion would need.

    ``progress(fraction)`` is called between batches. Joint friction as
    ``sc.prescribed.friction``. Returns a Result with the vehicle series (q_ref = q: the
    motion is exact). ``hydroarm.simulate`` runs this for a scenario of mode "prescribed".
    A C_d correlation used above its Reynolds range warns once per segment, with the run's
    largest Re.
    """
    from hydroarm.hydro.drag_coefficient import one_reynolds_warning_per_segment

    with one_reynolds_warning_per_segment():
        return _run_prescribed(sc, progress)


def _run_prescribed(sc: Scenario, progress: Callable[[float], None] | None) -> Result:
    from hydroarm.hydro.environment import Environment, environment_fields
    from hydroarm.plant.api import inverse_dynamics_details
    from hydroarm.plant.breakdown import EFFECTS, hydro_breakdown

    t0 = time.perf_counter()
    model, env, base = sc.model, sc.environment, sc.base
    n = model.dof
    friction = bool(sc.prescribed.friction)
    t = np.arange(sc.samples) * sc.output_every * sc.dt
    s = sc.trajectory.sample(t)
    q, qd, qdd = s.q, s.qd, s.qdd
    T = len(t)
    tau = np.empty((T, n))
    jw, bw = np.empty((T, n, 6)), np.empty((T, 6))
    com = [np.empty((T, n, 3)) for _ in range(3)]
    effects = {k: np.empty((T, n)) for k in EFFECTS}
    fluid = env if env is not None else Environment.vacuum()
    steps = max(1, math.ceil(T / CHUNK_SAMPLES))
    for c in range(steps):
        a, b = c * CHUNK_SAMPLES, min(T, (c + 1) * CHUNK_SAMPLES)
        args = (model, q[a:b], qd[a:b], qdd[a:b])
        d = inverse_dynamics_details(*args, env=env, base=base, t=t[a:b], friction=friction)
        tau[a:b], jw[a:b], bw[a:b] = d.tau, d.joint_wrench_world, d.base_wrench_world
        com[0][a:b], com[1][a:b], com[2][a:b] = (
            d.com_position,
            d.com_velocity,
            d.com_acceleration,
        )
        parts = hydro_breakdown(*args, fluid, base=base, t=t[a:b], friction=friction)
        for k in EFFECTS:
            effects[k][a:b] = getattr(parts, k)
        if progress is not None:
            progress(b / T)
    t1 = time.perf_counter()
    P = model.packed
    over_speed = [
        j.name for i, j in enumerate(model.joints) if np.any(np.abs(qd[:, i]) > j.velocity_limit)
    ]
    meta = {
        "scenario": sc.data,
        **environment_fields(env),
        "effort_limits": [float(x) if np.isfinite(x) else None for x in P.tau_max],
        "timings_s": {"inverse_dynamics": t1 - t0},
        "mode": "prescribed",
        "friction": friction,
        "velocity_limit_exceeded": over_speed,
    }
    vehicle = vehicle_kinematics(base, t, *com)
    names = tuple(j.name for j in model.joints)
    units = [UNITS[j.type]["tau"] for j in model.joints]
    result = Result(
        t=t,
        q=q,
        qd=qd,
        qdd=qdd,
        q_ref=q,
        qd_ref=qd,
        qdd_ref=qdd,
        tau=tau,
        tau_effects=effects,
        com_position=com[0],
        com_velocity=com[1],
        com_acceleration=com[2],
        joint_wrench=jw,
        base_wrench=bw,
        events=tuple(
            sorted(
                _limit_events(sc, t, q)
                + limit_events(t, tau, P.tau_max, names, units, prescribed=True),
                key=lambda e: e.time,
            )
        ),
        model_name=model.name,
        scenario_name=sc.name,
        joint_names=names,
        joint_types=tuple(j.type for j in model.joints),
        link_names=tuple(b.name for b in model.links),
        meta=meta,
        vehicle=vehicle,
    )
    result.meta["timings_s"]["postprocess"] = time.perf_counter() - t1
    return result


__all__ = [
    "VEHICLE_CSV",
    "VEHICLE_NPZ",
    "VEHICLE_SERIES",
    "base_from_data",
    "base_series",
    "run_prescribed",
    "vehicle_kinematics",
    "with_vehicle",
]
