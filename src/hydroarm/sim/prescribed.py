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

Units: s, m, m/s, m/s², rad, rad/s, rad/s², N·m, N. The Result (hydroarm.sim.result) holds the
motion as q, q̇, q̈ (and as the reference: q_ref = q), τ, τ by effect, the world CM series and
the wrenches (world axes); the vehicle-frame series ride beside it in a PrescribedResult,
saved as ``vehicle.csv`` and ``vehicle.npz``::

    pr = run_prescribed(load_scenario("adams"))
    pr.tau, pr.com_position, pr.vehicle["com_position_vehicle"], pr.save("out/adams")
"""

from __future__ import annotations

import math
import os
import time
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from hydroarm.base_motion import BaseMotion, ConstantAcceleration, ConstantVelocity, FixedBase
from hydroarm.fileio import write_atomic, write_atomic_with
from hydroarm.sim.result import Result, csv_table
from hydroarm.validation import InputError

if TYPE_CHECKING:
    from hydroarm.sim.scenario import Scenario

VEHICLE_CSV = "vehicle.csv"
VEHICLE_NPZ = "vehicle.npz"
VEHICLE_FORMAT = "hydroarm.sim.PrescribedResult/1"
#: samples per inverse-dynamics batch (bounded memory, progress between batches)
CHUNK_SAMPLES = 20_000

#: The vehicle series: name → (shape after the time axis, with "n" for the links; unit).
VEHICLE_SERIES: dict[str, tuple[tuple[Any, ...], str]] = {
    "base_position": ((3,), "m"),
    "base_velocity": ((3,), "m/s"),
    "base_acceleration": ((3,), "m/s²"),
    "base_rotation": ((3, 3), "1"),
    "base_angular_velocity": ((3,), "rad/s"),
    "base_angular_acceleration": ((3,), "rad/s²"),
    "com_position_vehicle": (("n", 3), "m"),
    "com_velocity_vehicle": (("n", 3), "m/s"),
    "com_acceleration_vehicle": (("n", 3), "m/s²"),
}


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
@dataclass(frozen=True, eq=False)
class PrescribedResult:
    """A Result and the vehicle series beside it (``vehicle``: VEHICLE_SERIES name → array,
    time first, read-only copies).

    Every attribute of the Result is available on it (``pr.tau``, ``pr.summary()``, …);
    ``save`` also writes ``vehicle.csv`` and ``vehicle.npz``, ``load`` reads them back (or
    recomputes them from the saved scenario's base motion for a result saved without them),
    ``plot`` also draws the CM kinematics.
    """

    result: Result
    vehicle: Mapping[str, np.ndarray]

    def __post_init__(self) -> None:
        if not isinstance(self.result, Result):
            raise InputError(f"result must be a Result, got {type(self.result).__name__}")
        T, n = self.result.samples, self.result.n
        vehicle = {}
        for name, (shape, _) in VEHICLE_SERIES.items():
            if name not in self.vehicle:
                raise InputError(f"vehicle lacks the series {name!r}")
            arr = np.array(self.vehicle[name], dtype=float)
            want = (T, *(n if s == "n" else s for s in shape))
            if arr.shape != want:
                raise InputError(f"vehicle[{name!r}] must have shape {want}, got {arr.shape}")
            arr.setflags(write=False)
            vehicle[name] = arr
        extra = set(self.vehicle) - set(VEHICLE_SERIES)
        if extra:
            raise InputError(f"vehicle has unknown series {sorted(extra)}")
        object.__setattr__(self, "vehicle", vehicle)

    def __getattr__(self, name: str) -> Any:
        # only called when normal lookup fails: delegate to the Result
        if name in ("result", "vehicle") or name.startswith("__"):
            raise AttributeError(name)
        return getattr(self.result, name)

    def __eq__(self, other: object) -> bool:
        if not isinstance(other, PrescribedResult):
            return NotImplemented
        return self.result == other.result and all(
            np.array_equal(self.vehicle[k], other.vehicle[k]) for k in VEHICLE_SERIES
        )

    __hash__ = None  # type: ignore[assignment]

    def __repr__(self) -> str:
        return f"<PrescribedResult {self.result!r}>"

    # -- files -----------------------------------------------------------------------------
    def vehicle_csv(self) -> str:
        """``vehicle.csv``: t, the vehicle reference point (world: position, velocity,
        acceleration, roll-pitch-yaw, angular velocity and acceleration) and each link's CM
        relative to the vehicle, in the vehicle frame; units in the header."""
        from hydroarm.spatial import matrix_to_rpy

        v, r = self.vehicle, self.result
        header, cols = ["t [s]"], [r.t]
        for name, unit in (
            ("base_position", "m"),
            ("base_velocity", "m/s"),
            ("base_acceleration", "m/s²"),
        ):
            q = name.removeprefix("base_")
            header += [f"vehicle_{q}_{c} [{unit}]" for c in "xyz"]
            cols.append(v[name])
        header += [f"vehicle_{a} [rad]" for a in ("roll", "pitch", "yaw")]
        rpy = np.array([matrix_to_rpy(R) for R in v["base_rotation"]]).reshape(r.samples, 3)
        cols.append(rpy)
        for name, unit in (
            ("base_angular_velocity", "rad/s"),
            ("base_angular_acceleration", "rad/s²"),
        ):
            q = name.removeprefix("base_")
            header += [f"vehicle_{q}_{c} [{unit}]" for c in "xyz"]
            cols.append(v[name])
        for name in ("com_position_vehicle", "com_velocity_vehicle", "com_acceleration_vehicle"):
            unit = VEHICLE_SERIES[name][1]
            q = name.removesuffix("_vehicle")
            header += [
                f"{q}_{c} {link} [{unit}] (vehicle frame)" for link in r.link_names for c in "xyz"
            ]
            cols.append(v[name].reshape(r.samples, 3 * r.n))
        return csv_table(header, cols)

    def save(self, directory: str | os.PathLike) -> list[Path]:
        """Write ``vehicle.csv`` and ``vehicle.npz``, then the Result's files (Result.save,
        summary.json last) to ``directory``; every file atomically. Returns the paths."""
        out = Path(directory)
        out.mkdir(parents=True, exist_ok=True)
        write_atomic(out / VEHICLE_CSV, self.vehicle_csv())
        arrays = {"format": np.array(VEHICLE_FORMAT), **self.vehicle}
        write_atomic_with(out / VEHICLE_NPZ, lambda f: np.savez(f, **arrays))
        return [out / VEHICLE_CSV, out / VEHICLE_NPZ, *self.result.save(out)]

    @classmethod
    def load(cls, directory: str | os.PathLike) -> PrescribedResult:
        """The run saved in ``directory``: Result.load, and ``vehicle.npz`` if there (else the
        vehicle series recomputed from the saved scenario's base motion)."""
        path = Path(directory)
        result = Result.load(path)
        npz = (path if path.is_dir() else path.parent) / VEHICLE_NPZ
        if npz.is_file():
            with np.load(npz, allow_pickle=False) as d:
                if "format" not in d.files or str(d["format"]) != VEHICLE_FORMAT:
                    raise InputError(
                        f"{str(npz)!r} is not a saved vehicle series ({VEHICLE_FORMAT})"
                    )
                vehicle = {k: d[k] for k in VEHICLE_SERIES}
            return cls(result, vehicle)
        return with_vehicle(result)

    def plot(self, directory: str | os.PathLike, svg: bool = False) -> list[Path]:
        """Write the figures of a prescribed run (hydroarm.viz.paper_figures.plot_prescribed):
        joint motion, torques, torque by effect and the CM kinematics; returns the paths."""
        from hydroarm.viz.paper_figures import plot_prescribed

        return plot_prescribed(self, directory, svg=svg)


def with_vehicle(result: Result, base: BaseMotion | None = None) -> PrescribedResult:
    """``result`` with its vehicle series, computed from its world CM series and ``base``
    (default: the base motion of the scenario saved in its meta; fixed at the world origin if
    none)."""
    if base is None:
        base = base_from_data(result.meta.get("scenario", {}).get("base"))
    vehicle = vehicle_kinematics(
        base, result.t, result.com_position, result.com_velocity, result.com_acceleration
    )
    return PrescribedResult(result, vehicle)


# -------------------------------------------------------------------------------- the run
def _limit_events(sc: Scenario, t: np.ndarray, q: np.ndarray) -> list[dict[str, Any]]:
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
                {
                    "time": float(t[k]),
                    "kind": "joint_limit",
                    "joint": j,
                    "message": (
                        f"the prescribed motion takes joint {joint.name} beyond its position "
                        f"limits [{joint.lower:.6g}, {joint.upper:.6g}] {unit} at "
                        f"t = {t[k]:.4f} s (q = {q[k, j]:.6g} {unit})"
                    ),
                }
            )
    return sorted(events, key=lambda e: e["time"])


def run_prescribed(
    sc: Scenario, progress: Callable[[float], None] | None = None
) -> PrescribedResult:
    """Inverse dynamics along scenario ``sc``'s trajectory and base motion, at its output
    samples t_k = k · output_every · dt (module docstring). Any scenario works; for
    ``mode = "simulate"`` this is the torque its reference motion would need.

    ``progress(fraction)`` is called between batches. Joint friction as
    ``sc.prescribed.friction``. Returns a PrescribedResult (q_ref = q: the motion is exact).
    """
    from hydroarm.dynamics.api import inverse_dynamics_details
    from hydroarm.hydro.breakdown import EFFECTS, hydro_breakdown
    from hydroarm.hydro.environment import Environment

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
        "environment": "vacuum" if env is None else env.name,
        "effort_limits": [float(x) if np.isfinite(x) else None for x in P.tau_max],
        "timings_s": {"inverse_dynamics": t1 - t0},
        "mode": "prescribed",
        "friction": friction,
        "velocity_limit_exceeded": over_speed,
    }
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
        events=tuple(_limit_events(sc, t, q)),
        model_name=model.name,
        scenario_name=sc.name,
        joint_names=tuple(j.name for j in model.joints),
        joint_types=tuple(j.type for j in model.joints),
        link_names=tuple(b.name for b in model.links),
        meta=meta,
    )
    pr = PrescribedResult(result, vehicle_kinematics(base, t, *com))
    pr.result.meta["timings_s"]["postprocess"] = time.perf_counter() - t1
    return pr


def run_scenario(
    sc: Scenario, progress: Callable[[float], None] | None = None
) -> Result | PrescribedResult:
    """Run scenario ``sc`` by its mode: ``run_prescribed`` for "prescribed", else
    ``hydroarm.sim.simulate.simulate`` (a Result)."""
    if getattr(sc, "mode", "simulate") == "prescribed":
        return run_prescribed(sc, progress)
    from hydroarm.sim.simulate import simulate

    return simulate(sc, progress=progress)


__all__ = [
    "PrescribedResult",
    "VEHICLE_CSV",
    "VEHICLE_NPZ",
    "VEHICLE_SERIES",
    "base_from_data",
    "base_series",
    "run_prescribed",
    "run_scenario",
    "vehicle_kinematics",
    "with_vehicle",
]
