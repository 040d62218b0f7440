"""The compiled stepping loop: plant (ABA with every hydro effect), the controller inside the
loop at its own rate with zero-order hold, joint stops, and divergence checks.

One call advances a chunk of steps k0 … k1-1 from the state in ``x`` (q | q̇, updated in
place), so the Python driver can show progress, bound memory (the base array holds only the
chunk's half steps) and stop cleanly. Fixed-step methods: classic RK4 (method 0) and
semi-implicit (symplectic) Euler, q̇ ← q̇ + dt q̈(q, q̇), q ← q + dt q̇ (method 1).

The plant is the arm buffer ``AB`` (dynamics/arrays.py) in its fluid buffer ``FB``
(hydro/fluid_arrays.py; the run's own: the stage writes its scratch and REMAX), stepped by
plant/compiled.py's forward_state on one workspace; ``field``, ``cfield`` the plant's and the
controller's fluid's field_switch (None: the stage's field path is not compiled).

Controllers (the controller's own model ``cAB``/``cFB`` and base array ``CBASE``):
0 none (τ = 0), 1 PID τ = Kp e + Kd ė + Ki I + τ_ff, 2 the same + G(q_m) (gravity and
buoyancy of the controller's model), 3 computed torque τ = RNEA_c(q_m, q̇_m, q̈_r + Kp e + Kd ė)
(friction of the controller's model included). e = q_r − q_m with q_m the measured position
(encoder quantisation to ``enc_res`` rad, then additive noise), ė likewise with the measured
velocity; τ_ff the feed-forward row of REF (the fluid's, computed by the caller). Saturation
clips τ to ±τ_max. The integral I = ∫ e dt (rad·s, ``integ``, carried between chunks) advances
after each control instant by forward Euler over the control period T_c, with the anti-windup
``anti_windup``: 0 none, I += T_c e; 1 conditional integration, the same except for a joint
whose torque was clipped while e pushes it further out (e τ > 0); 2 back-calculation,
I += T_c (e + kb (τ_clipped − τ)), kb = 1/(Ki T_t) per joint. Ki = 0 is PD exactly.

Joint stops: beyond a limit, τ_stop = −k (q − q_lim) − d q̇ (d only while moving
further out), added to the plant's torque at every stage.

Local error: after each step the error of the step is estimated per joint velocity and a
step whose estimate exceeds ``err_tol`` (rad/s or m/s; ≤ 0: off) is an event (EV_STEP_ERROR:
for a joint as it starts exceeding, again only after ERR_QUIET estimates within it): for RK4
the difference from the embedded midpoint solution x + dt·k2 (its stages are RK4's first two,
so no extra evaluation), dt/6 |k1 − 4 k2 + 2 k3 + k4|, the midpoint's local error (O(dt³): in
practice an upper estimate of RK4's O(dt⁵)); for semi-implicit Euler, every ERR_EVERY steps,
the difference from the trapezoid, dt/2 |q̈(x_{k+1}) − q̈(x_k)| with the same torque (one
evaluation more every ERR_EVERY steps).
docs/simulation.md, "Stiffness".

Status codes: 0 ran to k1; 1 non-finite state; 2 |q̇| above QD_BLOWUP.
"""

from __future__ import annotations

import math

import numpy as np

from hydroarm.base_row import B_G, B_RV, B_VEC_LEN
from hydroarm.jit import kernel
from hydroarm.plant.compiled import forward_state, inverse_state, workspace_size

QD_BLOWUP = 1.0e4  # rad/s: a state this fast has diverged
EV_LIMIT, EV_SATURATION, EV_STEP_ERROR = 0, 1, 2
#: semi-implicit Euler: steps between local error estimates (each costs one evaluation)
ERR_EVERY = 10
#: a joint's next step_error event needs this many estimates in a row within the tolerance
ERR_QUIET = 100


@kernel
def stop_torque(q, qd, lo, hi, k, d, out):
    """Joint-stop torques (n,) into ``out``; returns a bitmask-free count of joints in a stop."""
    inside = 0
    for i in range(q.shape[0]):
        t = 0.0
        if q[i] > hi[i]:
            t = -k * (q[i] - hi[i])
            if qd[i] > 0.0:
                t -= d * qd[i]
            inside += 1
        elif q[i] < lo[i]:
            t = -k * (q[i] - lo[i])
            if qd[i] < 0.0:
                t -= d * qd[i]
            inside += 1
        out[i] = t
    return inside


@kernel
def step_chunk(
    AB,
    FB,
    cAB,
    cFB,
    x,
    tau_hold,
    k0,
    k1,
    dt,
    method,
    control_every,
    output_every,
    BASE,
    CBASE,
    REF,
    NOISE,
    ctrl,
    kp,
    kd,
    ki,
    integ,
    anti_windup,
    kb,
    tau_max,
    saturate,
    enc_res,
    lo,
    hi,
    ks,
    ds,
    enforce,
    OUT_X,
    OUT_TAU,
    OUT_STOP,
    EVENTS,
    n_events,
    flags,
    k_stop,
    c0,
    scratch,
    field,
    cfield,
    err_tol=-1.0,
):
    """Advance steps k0 … k1-1 (module docstring). BASE/CBASE (2 (k1-k0) + 1, BASE_LEN) per
    half step of the chunk (or 1 row: constant); REF (·, 4, n) q_r, q̇_r, q̈_r, τ_ff and NOISE
    (·, 2, n) per control instant from control index c0 on; OUT_X (·, 2n), OUT_TAU, OUT_STOP
    (·, n) per output sample (global output index); lo, hi (n,) the joint limits, ks, ds the
    stops' stiffness (N·m/rad) and damping (N·m·s/rad); EVENTS (m, 3) [step, kind, joint],
    recorded when a joint enters a stop or saturation or its step error starts exceeding
    ``err_tol``; flags (3, n) int (in a stop, saturated, estimates left
    until a step error is a new event) carried between chunks; tau_hold (n,) the held torque;
    integ (n,) the PID integral, ki and kb (n,) its gains (module docstring). Step k_stop
    (the run's last instant) is controlled and sampled but not integrated; ``scratch`` the
    arrays of ``chunk_scratch``. Returns (status, next step, n_events)."""
    n = x.shape[0] // 2
    # the switches as bool values, not constants written in the calls: Numba compiles a
    # callee (and all of its callees) once per Literal[bool] combination it is passed, and
    # the post-processing passes them from Python (docs/architecture.md)
    friction = np.bool_(True)  # the plant's joint friction
    no_fext = np.bool_(False)  # no wrench of the caller's: the fluid's only
    model_friction = ctrl == 3  # computed torque models the friction; G(q_m) has none
    WS, cWS, fext, qm, qdm, acc, zeros, cb, tq, tu, ts, xs, k1s, k2s, k3s, k4s = scratch
    const_base = BASE.shape[0] == 1
    const_cbase = CBASE.shape[0] == 1
    for k in range(k0, k1):
        h = 2 * (k - k0)
        b0 = 0 if const_base else h
        b1 = 0 if const_base else h + 1
        b2 = 0 if const_base else h + 2
        q = x[0:n]
        qd = x[n : 2 * n]
        # --- controller, at its rate, zero-order hold
        if k % control_every == 0:
            cr = k // control_every - c0
            for i in range(n):
                qi = q[i]
                if enc_res[i] > 0.0:
                    qi = enc_res[i] * math.floor(qi / enc_res[i] + 0.5)
                qm[i] = qi + NOISE[cr, 0, i]
                qdm[i] = qd[i] + NOISE[cr, 1, i]
            cbi = 0 if const_cbase else h
            if ctrl == 0:
                for i in range(n):
                    tau_hold[i] = 0.0
            elif ctrl == 3:
                for i in range(n):
                    acc[i] = (
                        REF[cr, 2, i]
                        + kp[i] * (REF[cr, 0, i] - qm[i])
                        + kd[i] * (REF[cr, 1, i] - qdm[i])
                    )
                inverse_state(
                    cAB, cFB, cWS, qm, qdm, acc, CBASE[cbi], fext, no_fext, model_friction,
                    tau_hold, cfield,
                )  # fmt: skip
            else:
                for i in range(n):
                    tau_hold[i] = kp[i] * (REF[cr, 0, i] - qm[i]) + kd[i] * (REF[cr, 1, i] - qdm[i])
                    tau_hold[i] += ki[i] * integ[i] + REF[cr, 3, i]
                if ctrl == 2:
                    # G(q_m): gravity (and buoyancy) only: no base motion, no current
                    for j in range(cb.shape[0]):
                        cb[j] = 0.0
                    for j in range(B_G, B_G + B_VEC_LEN):
                        cb[j] = CBASE[cbi, j]
                    for j in range(B_RV, cb.shape[0]):  # vehicle pose and time
                        cb[j] = CBASE[cbi, j]
                    inverse_state(
                        cAB, cFB, cWS, qm, zeros, zeros, cb, fext, no_fext, model_friction, tq,
                        cfield,
                    )  # fmt: skip
                    for i in range(n):
                        tau_hold[i] += tq[i]
            for i in range(n):
                tu[i] = tau_hold[i]
            if saturate:
                for i in range(n):
                    sat = 0
                    if tau_hold[i] > tau_max[i]:
                        tau_hold[i] = tau_max[i]
                        sat = 1
                    elif tau_hold[i] < -tau_max[i]:
                        tau_hold[i] = -tau_max[i]
                        sat = 1
                    if sat == 1 and flags[1, i] == 0 and n_events < EVENTS.shape[0]:
                        EVENTS[n_events, 0] = k
                        EVENTS[n_events, 1] = EV_SATURATION
                        EVENTS[n_events, 2] = i
                        n_events += 1
                    flags[1, i] = sat
            if ctrl == 1 or ctrl == 2:
                for i in range(n):
                    e = REF[cr, 0, i] - qm[i]
                    if anti_windup == 1 and flags[1, i] == 1 and e * tau_hold[i] > 0.0:
                        continue
                    integ[i] += control_every * dt * (e + kb[i] * (tau_hold[i] - tu[i]))
        # --- output sample at t_k (state, held torque, stop torque)
        if enforce:
            stop_torque(q, qd, lo, hi, ks, ds, ts)
        else:
            for i in range(n):
                ts[i] = 0.0
        if k % output_every == 0:
            o = k // output_every
            for j in range(2 * n):
                OUT_X[o, j] = x[j]
            for i in range(n):
                OUT_TAU[o, i] = tau_hold[i]
                OUT_STOP[o, i] = ts[i]
        if k == k_stop:
            return 0, k, n_events
        # --- step: one stage (semi-implicit Euler) or four (RK4)
        for stage in range(1 if method == 1 else 4):
            if stage == 0:
                for j in range(2 * n):
                    xs[j] = x[j]
                bb = b0
            elif stage == 1:
                for j in range(2 * n):
                    xs[j] = x[j] + 0.5 * dt * k1s[j]
                bb = b1
            elif stage == 2:
                for j in range(2 * n):
                    xs[j] = x[j] + 0.5 * dt * k2s[j]
                bb = b1
            else:
                for j in range(2 * n):
                    xs[j] = x[j] + dt * k3s[j]
                bb = b2
            qs = xs[0:n]
            qds = xs[n : 2 * n]
            if enforce:
                stop_torque(qs, qds, lo, hi, ks, ds, tq)
            else:
                for i in range(n):
                    tq[i] = 0.0
            for i in range(n):
                tq[i] += tau_hold[i]
            forward_state(AB, FB, WS, qs, qds, tq, BASE[bb], fext, no_fext, friction, acc, field)
            kk = k1s if stage == 0 else (k2s if stage == 1 else (k3s if stage == 2 else k4s))
            for i in range(n):
                kk[i] = qds[i]
                kk[n + i] = acc[i]
        if method == 1:
            for i in range(n):
                x[n + i] += dt * k1s[n + i]
                x[i] += dt * x[n + i]
        else:
            for j in range(2 * n):
                x[j] += dt / 6.0 * (k1s[j] + 2.0 * k2s[j] + 2.0 * k3s[j] + k4s[j])
        # --- local error estimate of the step (module docstring)
        if err_tol > 0.0 and (method == 0 or k % ERR_EVERY == 0):
            if method == 1:
                for j in range(2 * n):
                    xs[j] = x[j]
                if enforce:
                    stop_torque(xs[0:n], xs[n : 2 * n], lo, hi, ks, ds, tq)
                else:
                    for i in range(n):
                        tq[i] = 0.0
                for i in range(n):
                    tq[i] += tau_hold[i]
                forward_state(
                    AB, FB, WS, xs[0:n], xs[n : 2 * n], tq, BASE[b2], fext, no_fext, friction,
                    acc, field,
                )  # fmt: skip
            for i in range(n):
                if method == 0:
                    a1, a2, a3, a4 = k1s[n + i], k2s[n + i], k3s[n + i], k4s[n + i]
                    err = dt / 6.0 * abs(a1 - 4.0 * a2 + 2.0 * a3 + a4)
                else:
                    err = 0.5 * dt * abs(acc[i] - k1s[n + i])
                if err > err_tol:
                    if flags[2, i] == 0 and n_events < EVENTS.shape[0]:
                        EVENTS[n_events, 0] = k
                        EVENTS[n_events, 1] = EV_STEP_ERROR
                        EVENTS[n_events, 2] = i
                        n_events += 1
                    flags[2, i] = ERR_QUIET
                elif flags[2, i] > 0:
                    flags[2, i] -= 1
        # --- events and divergence
        for i in range(n):
            now = x[i] > hi[i] or x[i] < lo[i]
            if now and flags[0, i] == 0 and n_events < EVENTS.shape[0]:
                EVENTS[n_events, 0] = k + 1
                EVENTS[n_events, 1] = EV_LIMIT
                EVENTS[n_events, 2] = i
                n_events += 1
            flags[0, i] = 1 if now else 0
        for j in range(2 * n):
            if not math.isfinite(x[j]):
                return 1, k + 1, n_events
        for i in range(n):
            if abs(x[n + i]) > QD_BLOWUP:
                return 2, k + 1, n_events
    return 0, k1, n_events


def chunk_scratch(n: int, base_len: int) -> tuple:
    """The arrays step_chunk works in, for an n-joint arm and base rows of ``base_len``
    entries (allocate once per run)."""
    w = workspace_size(n)
    return (
        np.empty(w), np.empty(w), np.zeros((n, 6)), np.empty(n), np.empty(n), np.empty(n),
        np.zeros(n), np.empty(base_len), np.empty(n), np.empty(n), np.empty(n),
        np.empty(2 * n), np.empty(2 * n), np.empty(2 * n), np.empty(2 * n), np.empty(2 * n),
    )  # fmt: skip
