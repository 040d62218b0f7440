"""A three-finger gripper with FSR pads closing on a compliant object, under grip-force control.

The model (SI units; docs/skin.md, "The gripper" and "The controller"):

- Fingers are equally spaced and move radially; finger i's closure s_i (m) is how far it has
  travelled in from ``open_radius``. A position servo follows the command c_i with a time
  constant τ and a speed limit: ṡ = clip((c - s)/τ, -v_max, v_max).
- The object is a circle of the given diameter whose centre lies at random in a disc of radius
  ``placement_error``; it is held in place (by the palm) and each finger squeezes its own
  Kelvin-Voigt contact: F_i = max(0, k·δ_i + c·δ̇_i) while δ_i = s_i - s_c,i > 0, else 0.
- Each pad is an FSR (own part factor, hysteresis and drift state, noise) read through the
  divider or transimpedance amplifier and the ADC at ``sample_rate``; the controller turns
  the counts into a force with the pad's own calibration, low-pass filters it and subtracts
  the tare (the pre-contact reading: the depth preload and any offset).
- The controller: tare over [0, start_time); approach at ``approach_speed`` until the
  estimate exceeds ``contact_threshold``; then a PI on the estimated force moves the finger,
  c = c_contact + kp·e + ∫ki·e dt, e = target - F̂, with back-calculation anti-windup; above
  ``force_guard`` a finger never pushes further. Once the estimate's mean over the last
  ``hold_time`` is within ``hold_band`` of the target, the finger locks (holds its position:
  the PI would otherwise follow the pad's creep and unload the object) until that mean leaves
  ``release_band`` or the finger slips. A held finger whose estimate stays below
  ``drop_fraction``·target for ``drop_time`` slips (it unlocks and the PI regrasps); every
  finger slipping at once is a drop: the object is gone, and the fingers stop where they are.
  (Not "below the contact threshold": an unloaded pad reads high for a while, on its
  unloading branch and through creep recovery.)

Runs are simulated as a batch (runs × fingers) in one stepping loop compiled with Numba on
first use (cached on disk); the loop mirrors FSRStream, Readout and law_force, and the tests
check it against them. Each run draws everything random from its own seed, so a run's result
does not depend on the batch it is simulated in. The servo step is exact (speed-limited, then
exponential), and so is the peak force between samples (except during a slip, where the
surface moves within the step).
"""

from __future__ import annotations

import csv
import io
import json
import math
import os
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from hydroarm.errors import InputError
from hydroarm.fileio import write_atomic
from hydroarm.sensors.calibration import Calibration, calibrate
from hydroarm.sensors.fsr import FSR, FSRStream, _creep_modes
from hydroarm.sensors.grip_scenario import GripScenario, load_grip_scenario
from hydroarm.sensors.readout import Divider
from hydroarm.sim.events import GRIP_EVENT_KINDS, Event

#: Controller phases, per finger.
WAIT, APPROACH, HOLD, STOPPED, MISSED = 0, 1, 2, 3, 4
PHASES = ("wait", "approach", "hold", "stopped", "missed")


@dataclass(frozen=True)
class GripMetrics:
    """How the grasp went, on the true contact force (N, s).

    Over the hold window [start_time, end) (end: the disturbance or the end of the run):
    ``settle_time`` from start_time until every finger's force stays within the tolerance
    (None: some finger never settles); ``overshoot`` the largest excess over the target (N,
    >= 0); ``steady_error`` the finger-mean force minus the target over the last
    ``steady_window`` s, the finger with the largest magnitude (N, signed). Over the whole
    run: ``peak_force`` (N, at the mechanical sub-step resolution) against ``damage_force``.
    """

    target_force: float
    tolerance: float
    damage_force: float
    settle_time: float | None
    settle_time_per_finger: tuple[float | None, ...]
    overshoot: float
    steady_error: float
    steady_error_per_finger: tuple[float, ...]
    peak_force: float
    peak_force_per_finger: tuple[float, ...]
    contact_time_per_finger: tuple[float | None, ...]

    @property
    def settled(self) -> bool:
        """Every finger settled within the tolerance."""
        return self.settle_time is not None

    @property
    def within_tolerance(self) -> bool:
        """The steady error of every finger is within the tolerance."""
        return abs(self.steady_error) <= self.tolerance

    @property
    def damaged(self) -> bool:
        """Some finger's force exceeded the object's damage force."""
        return self.peak_force > self.damage_force

    @property
    def ok(self) -> bool:
        return self.settled and self.within_tolerance and not self.damaged

    @property
    def overshoot_percent(self) -> float:
        return 100.0 * self.overshoot / self.target_force

    @property
    def peak_margin(self) -> float:
        """damage_force - peak_force (N)."""
        return self.damage_force - self.peak_force

    def to_dict(self) -> dict:
        return {
            "target_force_n": self.target_force,
            "tolerance_n": self.tolerance,
            "settle_time_s": self.settle_time,
            "settle_time_per_finger_s": list(self.settle_time_per_finger),
            "settled": self.settled,
            "overshoot_n": self.overshoot,
            "overshoot_percent": self.overshoot_percent,
            "steady_error_n": self.steady_error,
            "steady_error_per_finger_n": list(self.steady_error_per_finger),
            "within_tolerance": self.within_tolerance,
            "peak_force_n": self.peak_force,
            "peak_force_per_finger_n": list(self.peak_force_per_finger),
            "damage_force_n": self.damage_force,
            "peak_margin_n": self.peak_margin,
            "damaged": self.damaged,
            "contact_time_per_finger_s": list(self.contact_time_per_finger),
            "ok": self.ok,
        }


@dataclass(frozen=True, eq=False)
class GripRun:
    """One simulated grasp. Time along the first axis; one column per finger.

    ``t`` (T,) s; ``force`` true contact force (N), ``measured`` the controller's estimate
    (N, calibrated, filtered, tared), ``raw`` the unfiltered calibrated estimate (N, before
    the tare), ``resistance`` (Ω), ``counts`` (ADC codes), ``closure`` finger travel (m),
    ``command`` its servo command (m), ``phase`` (codes of PHASES), all (T, fingers).
    ``events``: what the controller noticed (hydroarm.sim.events.Event, kind one of
    GRIP_EVENT_KINDS, ``finger`` 0-based or None: all, ``force`` the estimate then, N).
    """

    scenario: GripScenario
    seed: int
    t: np.ndarray
    force: np.ndarray
    measured: np.ndarray
    raw: np.ndarray
    resistance: np.ndarray
    counts: np.ndarray
    closure: np.ndarray
    command: np.ndarray
    phase: np.ndarray
    part_factors: np.ndarray
    contact_closure: np.ndarray
    calibrations: tuple[Calibration, ...]
    tare: np.ndarray
    events: tuple[Event, ...]
    metrics: GripMetrics
    preload: float = 0.0
    warnings: tuple[str, ...] = field(default=())

    def plot(
        self,
        directory: str | os.PathLike,
        formats: Sequence[str] = ("png",),
        figures: Sequence[str] | None = None,
        *,
        svg: bool | None = None,
    ) -> list[Path]:
        """Write the grip figures ``figures`` (stems of hydroarm.viz.grip_plots.GRIP_FIGURES,
        default all) to ``directory`` in each of ``formats`` ("png", "svg", "pdf"); returns
        the paths, figure by figure. ``svg=True`` is a deprecated alias of adding "svg"."""
        from hydroarm.viz.grip_plots import plot_grip
        from hydroarm.viz.plots import figure_formats

        return plot_grip(self, directory, figure_formats(formats, svg), figures)

    def csv_tables(self) -> dict[str, str]:
        """{file name: CSV text} of the CSV files ``save`` writes: ``grip.csv`` (t and per
        finger the true force, the estimate, ADC counts, closure and command; units in the
        header) and ``events.csv``."""
        from hydroarm.sim.result import csv_table

        fingers = range(self.force.shape[1])
        header, cols = ["t [s]"], [self.t]
        for name, unit in (
            ("force", "N"),
            ("measured", "N"),
            ("counts", "1"),
            ("closure", "m"),
            ("command", "m"),
        ):
            header += [f"{name} finger{i + 1} [{unit}]" for i in fingers]
            cols.append(getattr(self, name).astype(float))
        buf = io.StringIO()
        w = csv.writer(buf, lineterminator="\n")
        w.writerow(["time [s]", "kind", "finger_index", "estimate [N]", "message"])
        for e in self.events:
            finger = "" if e.finger is None else e.finger
            w.writerow([repr(e.time), e.kind, finger, repr(e.force), e.message])
        return {"grip.csv": csv_table(header, cols), "events.csv": buf.getvalue()}

    def summary(self) -> dict:
        """The grasp in numbers, as plain JSON data: scenario, seed, the metrics
        (GripMetrics.to_dict, N and s), the calibrations, events by kind and the warnings."""
        kinds = [e.kind for e in self.events]
        return {
            "scenario": self.scenario.name,
            "seed": self.seed,
            "samples": int(self.t.size),
            "duration_s": float(self.t[-1] - self.t[0]) if self.t.size else 0.0,
            "preload_n": self.preload,
            "metrics": self.metrics.to_dict(),
            "calibration": [c.to_dict() for c in self.calibrations],
            "events": {
                "count": len(self.events),
                "by_kind": {k: kinds.count(k) for k in GRIP_EVENT_KINDS if k in kinds},
            },
            "warnings": list(self.warnings),
        }

    def save(self, directory: str | os.PathLike) -> list[Path]:
        """Write the grasp to ``directory`` (created if needed): ``grip.csv``, ``events.csv``
        and ``summary.json`` (last), each atomically. Returns the written paths."""
        out = Path(directory)
        out.mkdir(parents=True, exist_ok=True)
        written = []
        for name, text in self.csv_tables().items():
            write_atomic(out / name, text)
            written.append(out / name)
        text = json.dumps(self.summary(), indent=2, ensure_ascii=False, allow_nan=False)
        write_atomic(out / "summary.json", text + "\n")
        written.append(out / "summary.json")
        return written


def _scenario(scenario: GripScenario | str) -> GripScenario:
    if isinstance(scenario, GripScenario):
        return scenario
    return load_grip_scenario(scenario)


def _check_seeds(seeds) -> list[int]:
    out = []
    for s in seeds:
        if isinstance(s, bool) or not isinstance(s, int | np.integer) or s < 0:
            raise InputError(f"seeds must be integers >= 0, got {s!r}")
        out.append(int(s))
    if not out:
        raise InputError("give at least one seed")
    return out


def simulate_grip(scenario: GripScenario | str = "grip", seed: int | None = None) -> GripRun:
    """Simulate one grasp of ``scenario`` (a GripScenario, a built-in name or a file) with
    ``seed`` (default: the scenario's)."""
    sc = _scenario(scenario)
    return simulate_grip_batch(sc, [sc.seed if seed is None else seed])[0]


def _calibrate_pads(
    sc: GripScenario, parts: np.ndarray, rngs: list[np.random.Generator], readout
) -> list[list[Calibration]]:
    """Calibrate every pad (runs × fingers, part factors ``parts``) against the scenario's
    loads, in situ or on the bench: readings in increasing load order (the loading branch),
    noise from each run's generator, through the read-out chain (quantisation)."""
    cal = sc.calibration
    pad = sc.fsr(in_situ=cal.in_situ)
    loads = np.repeat(np.sort(np.asarray(cal.loads, dtype=float)), cal.repeats)
    T, (B, nf) = loads.size, parts.shape
    z = np.zeros((T, B, nf))
    za = np.zeros((T, B, nf))
    for b, rng in enumerate(rngs):
        if pad.noise > 0:
            z[:, b] = rng.standard_normal((T, nf))
        if readout.adc.noise > 0:
            za[:, b] = rng.standard_normal((T, nf))
    stream = FSRStream(pad, (B, nf), parts)
    R = np.stack([stream.step(np.full((B, nf), f), None, z[k]) for k, f in enumerate(loads)])
    counts = readout.counts(R, z=za if readout.adc.noise > 0 else None)
    return [
        [
            calibrate(loads, counts[:, b, i], law=cal.law, preload=pad.preload, readout=readout)
            for i in range(nf)
        ]
        for b in range(B)
    ]


def _contact_closure(sc: GripScenario, rng: np.random.Generator) -> np.ndarray:
    """Closure (m) at which each finger touches the object, its centre placed at random."""
    o, g = sc.object, sc.gripper
    R0 = o.diameter / 2
    rho = o.placement_error * math.sqrt(rng.random())
    phi = 2 * math.pi * rng.random()
    c = np.array([rho * math.cos(phi), rho * math.sin(phi)])
    ang = 2 * np.pi * np.arange(g.fingers) / g.fingers
    u = np.column_stack([np.cos(ang), np.sin(ang)])
    cu = u @ c
    hit = cu + np.sqrt(R0**2 - c @ c + cu**2)  # distance from the gripper axis along u_i
    return g.open_radius - hit


#: Event flags the kernel records per sample and finger (a drop is flagged on finger 0).
EVENT_BITS = GRIP_EVENT_KINDS  # bit i: GRIP_EVENT_KINDS[i]
_EV = {name: 1 << i for i, name in enumerate(EVENT_BITS)}
_DIST_KINDS = {"none": 0, "slip": 1, "drop": 2}


def simulate_grip_batch(scenario: GripScenario | str, seeds) -> list[GripRun]:
    """Simulate one grasp per seed (a batch axis; the stepping loop is compiled with Numba).
    Each run draws its part factors, object placement, calibration noise and read-out noise
    from its own seed, so a run does not depend on the batch it is in."""
    sc = _scenario(scenario)
    seeds = _check_seeds(seeds)
    B, nf = len(seeds), sc.gripper.fingers
    ctl, obj, grp, rd, dist = sc.controller, sc.object, sc.gripper, sc.readout, sc.disturbance
    readout = sc.readout_chain()
    fsr: FSR = sc.fsr(in_situ=True)
    dt = 1.0 / rd.sample_rate
    N = int(math.floor(sc.duration * rd.sample_rate + 1e-9)) + 1
    t = np.arange(N) * dt

    # ---- per-run draws ---------------------------------------------------------------------
    parts = np.empty((B, nf))
    s_c0 = np.empty((B, nf))
    cal = np.empty((2, B, nf))
    cal_pre = np.empty(B)
    z_fsr = np.zeros((N, B, nf))
    z_adc = np.zeros((N, B, nf))
    cal_rngs = []
    for b, seed in enumerate(seeds):
        r_part, r_place, r_cal, r_run = (
            np.random.default_rng(s) for s in np.random.SeedSequence(seed).spawn(4)
        )
        parts[b] = fsr.part_factors(nf, r_part)
        s_c0[b] = _contact_closure(sc, r_place)
        cal_rngs.append(r_cal)
        if fsr.noise > 0:
            z_fsr[:, b] = r_run.standard_normal((N, nf))
        if readout.adc.noise > 0:
            z_adc[:, b] = r_run.standard_normal((N, nf))
    calibrations = _calibrate_pads(sc, parts, cal_rngs, readout)
    for b, cals in enumerate(calibrations):
        cal[:, b] = np.array([c.params for c in cals]).T
        cal_pre[b] = cals[0].preload

    # ---- packed parameters -------------------------------------------------------------------
    cT = fsr.static_factor  # temperature (part factor 1)
    taus, w = _creep_modes()
    fe = readout.front_end
    divider = isinstance(fe, Divider)
    sat = fsr.saturation_force
    fsr_p = np.array(
        [
            fsr.actuation_force,
            math.log(fsr.open_resistance),
            math.log(sat) if sat is not None else math.inf,
            fsr.preload,
            fsr.hysteresis,
            fsr.hysteresis_width,
            fsr.drift if fsr.drift > 0 else 0.0,
            fsr.load_age,
            fsr.noise,
            fsr.open_resistance,
        ]
    )
    ro_p = np.array(
        [
            0.0 if divider else 1.0,
            fe.supply if divider else fe.v_ref,  # type: ignore[union-attr]
            fe.r_m if divider else fe.r_g,  # type: ignore[union-attr]
            0.0 if divider else fe.v_min,  # type: ignore[union-attr]
            fe.supply if divider else fe.v_max,  # type: ignore[union-attr]
            float(readout.adc.max_count),
            readout.adc.lsb,
            readout.adc.noise,
        ]
    )
    est_p = np.array(
        [
            0.0 if sc.calibration.law == "power" else 1.0,
            1.0 - math.exp(-dt / ctl.filter_time_constant) if ctl.filter_time_constant > 0 else 1.0,
            ctl.start_time,
            1.0 if ctl.tare else 0.0,
        ]
    )
    ctl_p = np.array(
        [
            ctl.target_force,
            ctl.tolerance,
            ctl.approach_speed,
            ctl.contact_threshold,
            ctl.kp,
            ctl.ki,
            ctl.force_guard,
            ctl.hold_band,
            float(max(1, math.ceil(ctl.hold_time / dt - 1e-9))),
            ctl.release_band,
            ctl.drop_fraction,
            float(max(1, math.ceil(ctl.drop_time / dt - 1e-9))),
        ]
    )
    mech_p = np.array(
        [
            obj.stiffness,
            obj.damping,
            grp.servo_time_constant,
            grp.max_speed,
            grp.open_radius - grp.min_radius,
            float(_DIST_KINDS[dist.kind]),
            dist.time,
            float(dist.finger),
            dist.distance,
            dist.duration,
        ]
    )
    out = {
        k: np.zeros((N, B, nf))
        for k in ("force", "measured", "raw", "resistance", "closure", "command")
    }
    counts = np.zeros((N, B, nf), dtype=np.int64)
    phase = np.zeros((N, B, nf), dtype=np.int8)
    flags = np.zeros((N, B, nf), dtype=np.int32)
    peak = np.zeros((B, nf))
    contact = np.full((B, nf), -1.0)
    tare = np.zeros((B, nf))
    _kernel()(
        dt,
        s_c0,
        mech_p,
        fsr._ln_f,
        fsr._ln_r,
        fsr_p,
        parts * cT,
        taus * fsr.drift_time,
        w,
        z_fsr,
        ro_p,
        z_adc,
        est_p,
        cal[0],
        cal[1],
        cal_pre,
        ctl_p,
        out["force"],
        out["measured"],
        out["raw"],
        out["resistance"],
        counts,
        out["closure"],
        out["command"],
        phase,
        flags,
        peak,
        contact,
        tare,
    )

    end = dist.time if dist.kind != "none" else sc.duration
    warnings = tuple(sc.warnings())
    runs = []
    for b, seed in enumerate(seeds):
        force = out["force"][:, b]
        metrics = _metrics(sc, t, force, peak[b], contact[b], end)
        runs.append(
            GripRun(
                scenario=sc,
                seed=seed,
                t=t,
                force=force,
                measured=out["measured"][:, b],
                raw=out["raw"][:, b],
                resistance=out["resistance"][:, b],
                counts=counts[:, b],
                closure=out["closure"][:, b],
                command=out["command"][:, b],
                phase=phase[:, b],
                part_factors=parts[b].copy(),
                contact_closure=s_c0[b].copy(),
                calibrations=tuple(calibrations[b]),
                tare=tare[b].copy(),
                events=_events(t, flags[:, b], out["measured"][:, b]),
                metrics=metrics,
                preload=fsr.preload,
                warnings=warnings,
            )
        )
    return runs


#: The order events of one sample are listed in (a drop comes after every finger's events).
_EVENT_ORDER = ("contact", "gripped", "slip", "unlock", "lock", "recovered", "guard", "missed")


def _event(time: float, kind: str, finger: int | None, force: float) -> Event:
    who = "every finger" if finger is None else f"finger {finger + 1}"
    return Event(
        time=time,
        kind=kind,
        finger=finger,
        force=force,
        message=f"{who}: {kind} at t = {time:.3f} s (estimate {force:.3f} N)",
    )


def _events(t: np.ndarray, flags: np.ndarray, measured: np.ndarray) -> tuple[Event, ...]:
    """The Events of the kernel's flags (T, fingers), in time order."""
    out = []
    for k in np.flatnonzero(flags.any(axis=1)):
        for i in np.flatnonzero(flags[k]):
            for name in _EVENT_ORDER:
                if flags[k, i] & _EV[name]:
                    out.append(_event(float(t[k]), name, int(i), float(measured[k, i])))
        if flags[k, 0] & _EV["drop"]:
            out.append(_event(float(t[k]), "drop", None, float(measured[k].mean())))
    return tuple(out)


_COMPILED = None


def _kernel():
    """The stepping loop, compiled on first use (Numba, cached on disk)."""
    global _COMPILED
    if _COMPILED is None:
        from hydroarm.jit import jit

        _COMPILED = jit(_grip_steps)
    return _COMPILED


def _grip_steps(
    dt,
    s_c0,
    mech_p,
    kF,
    kR,
    fsr_p,
    factor0,
    ctau,
    cw,
    z_fsr,
    ro_p,
    z_adc,
    est_p,
    cal_a,
    cal_b,
    cal_pre,
    ctl_p,
    o_force,
    o_meas,
    o_raw,
    o_R,
    o_counts,
    o_x,
    o_cmd,
    o_phase,
    o_flags,
    peak,
    contact,
    tare,
):  # pragma: no cover - compiled by Numba; its results are checked against the numpy classes
    """Every sample of every run: the pad (FSR curve, hysteresis, creep, noise), the read-out,
    the calibrated estimate, the controller and the exact servo step. Mirrors FSRStream.step,
    Readout.counts/resistance, law_force and the controller of the module text."""
    N, B, nf = o_force.shape
    k_obj, c_obj, tau, vmax, travel = mech_p[0], mech_p[1], mech_p[2], mech_p[3], mech_p[4]
    dkind, dtime, dfinger, ddist, ddur = (
        int(mech_p[5]),
        mech_p[6],
        int(mech_p[7]),
        mech_p[8],
        mech_p[9],
    )
    act, ln_open, ln_sat, preload = fsr_p[0], fsr_p[1], fsr_p[2], fsr_p[3]
    hyst, hwidth, drift, load_age, noise, r_open = (
        fsr_p[4],
        fsr_p[5],
        fsr_p[6],
        fsr_p[7],
        fsr_p[8],
        fsr_p[9],
    )
    tia, v1, r1, vmin, vtop, cmax, lsb, adc_noise = (
        ro_p[0] > 0.5,
        ro_p[1],
        ro_p[2],
        ro_p[3],
        ro_p[4],
        ro_p[5],
        ro_p[6],
        ro_p[7],
    )
    conductance, alpha, t_start, tare_on = est_p[0] > 0.5, est_p[1], est_p[2], est_p[3] > 0.5
    target, tol, v_app, thr, kp, ki, guard = (
        ctl_p[0],
        ctl_p[1],
        ctl_p[2],
        ctl_p[3],
        ctl_p[4],
        ctl_p[5],
        ctl_p[6],
    )
    hold_band, hold_n, release, drop_frac, drop_n_max = (
        ctl_p[7],
        int(ctl_p[8]),
        ctl_p[9],
        ctl_p[10],
        int(ctl_p[11]),
    )
    J = ctau.size
    nk = kF.size
    wsum = 0.0
    for j in range(J):
        wsum += cw[j]
    a_mode = np.empty(J)
    for j in range(J):
        a_mode[j] = -np.expm1(-dt / ctau[j])
    band = vmax * tau
    tiny = 1e-12
    for b in range(B):
        lam = np.zeros(nf)
        lnF_prev = np.zeros(nf)
        loaded = np.zeros(nf, dtype=np.bool_)
        y = np.zeros((nf, J))
        F_prev = np.zeros(nf)
        x = np.zeros(nf)
        v = np.zeros(nf)
        cmd = np.zeros(nf)
        phase = np.zeros(nf, dtype=np.int64)
        base = np.zeros(nf)
        integ = np.zeros(nf)
        filt = np.zeros(nf)
        tare_sum = np.zeros(nf)
        tare_b = np.zeros(nf)
        gripped = np.zeros(nf, dtype=np.bool_)
        slipping = np.zeros(nf, dtype=np.bool_)
        guard_on = np.zeros(nf, dtype=np.bool_)
        locked = np.zeros(nf, dtype=np.bool_)
        low_n = np.zeros(nf, dtype=np.int64)
        held_n = np.zeros(nf, dtype=np.int64)
        win = np.zeros((nf, max(hold_n, 1)))
        win_sum = np.zeros(nf)
        n_tare = 0
        for k in range(N):
            tk = k * dt
            for i in range(nf):
                # ---- the object's surface and the contact force at this sample -------------
                s, srate = s_c0[b, i], 0.0
                if dkind == 2 and tk >= dtime:
                    s = 1.0
                elif dkind == 1 and tk >= dtime and i == dfinger:
                    frac = min((tk - dtime) / ddur, 1.0)
                    s += ddist * frac
                    srate = ddist / ddur if frac < 1.0 else 0.0
                delta = x[i] - s
                F = 0.0
                if delta > 0:
                    F = max(k_obj * delta + c_obj * (v[i] - srate), 0.0)
                if F > 0 and contact[b, i] < 0:
                    contact[b, i] = tk
                o_force[k, b, i] = F
                # ---- the pad (FSRStream.step) ----------------------------------------------
                Ft = F + preload
                on = Ft >= act
                lnF = np.log(max(Ft, tiny))
                if hyst > 0.0:
                    lm = min(max(lam[i] - (lnF - lnF_prev[i]) / hwidth, 0.0), 1.0)
                    lam[i] = lm if (on and loaded[i]) else 0.0
                    lnF_prev[i] = lnF
                loaded[i] = on
                fac = factor0[b, i] * (1.0 - hyst * lam[i])
                if drift > 0.0:
                    acc = 0.0
                    for j in range(J):
                        if k == 0:
                            y[i, j] = Ft * -np.expm1(-load_age / ctau[j])
                        else:
                            y[i, j] += a_mode[j] * (F_prev[i] - y[i, j])
                        acc += y[i, j] * cw[j]
                    D = min(max(acc / max(Ft, tiny), 0.0), wsum)
                    fac = fac * max(1.0 - drift * D, 0.1)
                    F_prev[i] = Ft
                lx = min(lnF, ln_sat)
                # piecewise-linear in (ln F, ln R), extrapolated by the end segments
                if lx <= kF[0]:
                    lr = kR[0] + (kR[1] - kR[0]) / (kF[1] - kF[0]) * (lx - kF[0])
                elif lx >= kF[nk - 1]:
                    sl = (kR[nk - 1] - kR[nk - 2]) / (kF[nk - 1] - kF[nk - 2])
                    lr = kR[nk - 1] + sl * (lx - kF[nk - 1])
                else:
                    q = 1
                    while kF[q] < lx:
                        q += 1
                    lr = kR[q - 1] + (kR[q] - kR[q - 1]) * (lx - kF[q - 1]) / (kF[q] - kF[q - 1])
                lr += np.log(fac)
                R = np.exp(min(lr, ln_open))
                if Ft < act:
                    R = r_open
                if noise > 0.0:
                    R = R * np.exp(noise * z_fsr[k, b, i])
                o_R[k, b, i] = R
                # ---- read-out (Readout.counts, Readout.resistance) -------------------------
                V = min(max(-v1 * r1 / R, vmin), vtop) if tia else v1 * r1 / (r1 + R)
                if adc_noise > 0.0:
                    V += adc_noise * z_adc[k, b, i]
                code = min(max(np.floor(V / lsb), 0.0), cmax)
                o_counts[k, b, i] = int(code)
                Vm = (code + 0.5) * lsb
                if tia:
                    Rm = -v1 * r1 / Vm if Vm > 0 else np.inf
                else:
                    Vc = min(max(Vm, 0.0), v1)
                    Rm = r1 * (v1 - Vc) / Vc if Vc > 0 else np.inf
                # ---- calibrated estimate (law_force), filter, tare -------------------------
                Rm = max(Rm, 1e-3)
                if conductance:
                    est = (1.0 / Rm - cal_a[b, i]) / cal_b[b, i]
                else:
                    est = (Rm / cal_a[b, i]) ** (-1.0 / cal_b[b, i])
                raw = est - cal_pre[b]
                o_raw[k, b, i] = raw
                filt[i] = raw if k == 0 else filt[i] + alpha * (raw - filt[i])
                if tk < t_start:
                    tare_sum[i] += raw
                    if tare_on:
                        tare_b[i] = tare_sum[i] / (n_tare + 1)
                o_meas[k, b, i] = filt[i] - tare_b[i]
            if tk < t_start:
                n_tare += 1
            # ---- the controller, per finger ----------------------------------------------------
            lost = True
            for i in range(nf):
                fe = o_meas[k, b, i]
                fl = 0
                if tk >= t_start and phase[i] == 0:
                    phase[i] = 1
                if phase[i] == 1:
                    cmd[i] = min(cmd[i] + v_app * dt, travel)
                    if fe > thr:
                        fl |= 1
                        phase[i] = 2
                        base[i] = cmd[i]
                        integ[i] = 0.0
                    elif cmd[i] >= travel:
                        fl |= 256
                        phase[i] = 4
                if phase[i] == 2:
                    e = target - fe
                    if hold_band > 0:
                        # the estimate's mean over the last hold_time (a ring buffer)
                        slot = held_n[i] % hold_n
                        if held_n[i] >= hold_n:
                            win_sum[i] -= win[i, slot]
                        win[i, slot] = fe
                        win_sum[i] += fe
                        held_n[i] += 1
                        em = abs(target - win_sum[i] / hold_n)
                        full = held_n[i] >= hold_n
                        lock = full and (not locked[i]) and em <= hold_band
                        unlock = locked[i] and em > release
                        if lock:
                            fl |= 4
                        if unlock:
                            fl |= 8
                        locked[i] = (locked[i] or lock) and not unlock
                    want = base[i] + kp * e + integ[i] + ki * e * dt
                    over = fe > guard
                    if over and not guard_on[i]:
                        fl |= 128
                    guard_on[i] = over
                    if over:
                        want = min(want, x[i])
                    want = min(max(want, 0.0), travel)
                    if not locked[i]:
                        cmd[i] = want
                        integ[i] = want - base[i] - kp * e
                    if (not gripped[i]) and abs(e) <= tol:
                        fl |= 2
                        gripped[i] = True
                    low_n[i] = low_n[i] + 1 if (gripped[i] and fe < drop_frac * target) else 0
                    if low_n[i] >= drop_n_max and not slipping[i]:
                        fl |= 16
                        slipping[i] = True
                        if locked[i]:  # a slip unlocks at once: the PI regrasps
                            fl |= 8
                            locked[i] = False
                    if slipping[i] and abs(e) <= tol:
                        fl |= 32
                        slipping[i] = False
                if not (phase[i] == 2 and slipping[i]):
                    lost = False
                o_flags[k, b, i] = fl
            if lost:  # every finger slipping: the object is gone, stop
                o_flags[k, b, 0] |= 64
                for i in range(nf):
                    phase[i] = 3
                    cmd[i] = x[i]
            # ---- record, then the servo's exact step to the next sample ------------------------
            t_next = tk + dt
            for i in range(nf):
                o_x[k, b, i] = x[i]
                o_cmd[k, b, i] = cmd[i]
                o_phase[k, b, i] = phase[i]
                peak[b, i] = max(peak[b, i], o_force[k, b, i])
                e = cmd[i] - x[i]
                ae = abs(e)
                sg = 1.0 if e > 0 else (-1.0 if e < 0 else 0.0)
                t1 = min(max((ae - band) / vmax, 0.0), dt)
                ae1 = ae - vmax * t1
                ae2 = ae1 * np.exp(-(dt - t1) / tau)
                xs = (x[i], cmd[i] - sg * ae1, cmd[i] - sg * ae2)
                vs = (
                    sg * min(ae / tau, vmax),
                    sg * min(ae1 / tau, vmax),
                    sg * min(ae2 / tau, vmax),
                )
                for p in range(3):
                    tt = tk if p < 2 else t_next
                    s, srate = s_c0[b, i], 0.0
                    if dkind == 2 and tt >= dtime:
                        s = 1.0
                    elif dkind == 1 and tt >= dtime and i == dfinger:
                        frac = min((tt - dtime) / ddur, 1.0)
                        s += ddist * frac
                        srate = ddist / ddur if frac < 1.0 else 0.0
                    delta = xs[p] - s
                    if delta > 0:
                        peak[b, i] = max(peak[b, i], k_obj * delta + c_obj * (vs[p] - srate))
                x[i] = xs[2]
                v[i] = vs[2]
        for i in range(nf):
            tare[b, i] = tare_b[i]


def _metrics(
    sc: GripScenario,
    t: np.ndarray,
    force: np.ndarray,
    peak: np.ndarray,
    contact: np.ndarray,
    end: float,
) -> GripMetrics:
    """Metrics of one run; ``contact`` (fingers,) holds the true contact times, -1: none."""
    ctl = sc.controller
    target, tol = ctl.target_force, ctl.tolerance
    win = (t >= ctl.start_time) & (t < end)
    tw, fw = t[win], force[win]
    settle: list[float | None] = []
    for i in range(fw.shape[1]):
        out = np.abs(fw[:, i] - target) > tol
        if out[-1]:
            settle.append(None)
        elif not out.any():
            settle.append(0.0)
        else:
            last = int(np.flatnonzero(out)[-1])
            settle.append(float(tw[last + 1] - ctl.start_time))
    steady_mask = tw >= tw[-1] - sc.steady_window + 1e-12
    steady = fw[steady_mask].mean(axis=0) - target
    worst = int(np.argmax(np.abs(steady)))
    overshoot = float(max(0.0, np.max(fw) - target))
    return GripMetrics(
        target_force=target,
        tolerance=tol,
        damage_force=sc.object.damage_force,
        settle_time=None if any(s is None for s in settle) else max(settle),  # type: ignore[type-var]
        settle_time_per_finger=tuple(settle),
        overshoot=overshoot,
        steady_error=float(steady[worst]),
        steady_error_per_finger=tuple(float(s) for s in steady),
        peak_force=float(np.max(peak)),
        peak_force_per_finger=tuple(float(p) for p in peak),
        contact_time_per_finger=tuple(None if c < 0 else float(c) for c in contact),
    )


__all__ = [
    "PHASES",
    "GripMetrics",
    "GripRun",
    "simulate_grip",
    "simulate_grip_batch",
]
