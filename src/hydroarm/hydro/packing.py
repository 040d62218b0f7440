"""A model in an environment, packed for the compiled hydrodynamics (hydro/wrench_nb.py).

``HydroArrays`` is the tuple the kernels take (``hyd``), all float64:

- ``LH`` (n, LH_LEN) per link: M_A (36, row-major, [ω; v] about the link origin) | M_FK (36)
  | ρV (kg) | centre of buoyancy (3, m) | first segment | end segment (indices into SH);
- ``SH`` (m, SH_LEN) per segment: start p₀ (3) | unit axis e (3) | length L | diameter D
  | C_d kind (0 white, 1 cheng, 2 constant, 3 table) | constant C_d | table rows [t0, t1)
  | κ(L/D) (1 unless finite-length is on) | axial skin-friction coefficient | lumped (0/1)
  | Gauss points | first row in QP | L·m'_A (9, kg) | midpoint (3, m) | g = D/ν (s/m)
  | White's constants 6.8 g^-0.89 and 1.96 g^-0.5 (precomputed for the kernel);
- ``QP`` (Q, 2): Gauss-Legendre points as fractions of the length in [0, 1] and weights
  summing to 1, segment after segment;
- ``TRE``, ``TCD``: every drag table's Reynolds numbers and C_d, flat;
- ``ENV`` (ENV_LEN,): ρ | ν | drag on | buoyancy on | added mass on | Munk moment on | hydro on
  | field mode (free surface, waves or a current profile: hydro/field_nb.py);
- ``REMAX`` (m,): the largest Reynolds number each segment has met (the kernels write it);
- ``FLOW``: the packed flow field (``pack_flow`` below: a header, then the wave rows, the
  profile table and the schedule, in one array).

In uniform flow the constant added mass is also added into the arm's spatial inertias
(plant/api.py ``arm_buffer``: ``pack_arm(model, I_extra=M_A)``) so that CRBA and ABA see
M_RB + M_A; weight stays on the rigid mass alone.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING, NamedTuple

import numpy as np

from hydroarm.hydro.added_mass import (
    added_mass_matrices,
    froude_krylov_matrices,
    strip_mass_per_length,
)
from hydroarm.hydro.profiles import P_POWER, P_TABLE, P_UNIFORM
from hydroarm.hydro.waves import STRETCHING, W_A, WAVE_COLS, wave_table
from hydroarm.model.model import Model

if TYPE_CHECKING:
    from hydroarm.hydro.environment import Environment

#: Gauss-Legendre points per strip-theory segment unless the model file says otherwise; chosen
#: so that ‖τ_N − τ_200‖/‖τ_200‖ ≤ 0.5 % over random seed-arm states (tests/test_hydro_*.py)
DEFAULT_POINTS = 6

L_MA, L_MFK, L_RHOV, L_COB, L_S0, L_S1 = 0, 36, 72, 73, 76, 77
LH_LEN = 78
(S_P0, S_E, S_L, S_D, S_KIND, S_CD, S_T0, S_T1, S_KAPPA, S_SKIN, S_LUMP, S_NPTS, S_QOFF) = (
    0,
    3,
    6,
    7,
    8,
    9,
    10,
    11,
    12,
    13,
    14,
    15,
    16,
)
S_LMA, S_MID = 17, 26
S_G, S_W1, S_W2 = 29, 30, 31
SH_LEN = 32
E_RHO, E_NU, E_DRAG, E_BUOY, E_AM, E_MUNK, E_ON, E_FIELD = range(8)
ENV_LEN = 8


# -------------------------------------------------------------------- packed flow field
#: The packed flow field is ONE read-only float64 array (a plain array argument: flow_at took
#: about a third of the time of a 7-array tuple version). Header columns (FLOW_HDR_LEN):
#: F_SURF still-surface z (m; +inf without a surface) | F_HAS_SURF (0/1) | F_DEPTH water depth
#: d (m; -1 = deep) | F_G g (m/s²) | F_NWAVES components m | F_PKIND profile kind (0 uniform,
#: 1 power, 2 table) | F_EXP power exponent | F_STRETCH (0 none, 1 extrapolate, 2 wheeler)
#: | F_NPROF table rows k | F_NSCHED schedule points j | F_VARYING flow varies in space (0/1)
#: | F_CUR current (3, m/s, world, before the schedule) | F_OWAVES, F_OPZ, F_OPV, F_OST, F_OSS
#: offsets of the blocks that follow | F_AMP Σ a (m), the largest |η|. The blocks: WAVES
#: (m × WAVE_COLS, row-major; hydro/waves.py), PZ (k) depth below the still surface (m), PV
#: (k × 3) current there (m/s), schedule times (j, s) and scales (j).
(
    F_SURF,
    F_HAS_SURF,
    F_DEPTH,
    F_G,
    F_NWAVES,
    F_PKIND,
    F_EXP,
    F_STRETCH,
    F_NPROF,
    F_NSCHED,
    F_VARYING,
    F_CUR,
) = range(12)
F_OWAVES, F_OPZ, F_OPV, F_OST, F_OSS, F_AMP = range(14, 20)
FLOW_HDR_LEN = 20


class FlowViews(NamedTuple):
    """Read-only NumPy views of a packed flow array's blocks (``flow_views``)."""

    hdr: np.ndarray
    waves: np.ndarray
    pz: np.ndarray
    pv: np.ndarray
    current: np.ndarray
    times: np.ndarray
    scale: np.ndarray


def pack_flow(env: Environment | None) -> np.ndarray:
    """The flow field of ``env`` (None = no fluid) as one read-only float64 array for the
    compiled ``hydro/flow_nb.py`` and ``hydro/surface.py`` (layout above; ``flow_views`` gives
    its blocks), built once per environment and kept on it (``Environment.packed_flow``)."""
    return NO_FLOW if env is None else env.packed_flow


def build_flow(env: Environment | None) -> np.ndarray:
    """``pack_flow(env)`` built anew; None is still water without a surface under standard
    gravity (``Environment()``). Components of zero height are left out of WAVES."""
    if env is None:
        surface_z = depth = prof = sched = None
        g, waves, stretching, varying = 9.81, (), "none", False
        current = np.zeros(3)
    else:
        surface_z, depth, prof = env.surface_z, env.depth, env.current_profile
        sched, stretching, varying = env.current_schedule, env.wave_stretching, env.has_flow_field
        g = -float(env.gravity[2])
        waves = tuple(w for w in env.waves if w.height > 0.0)
        current = env.current
    HDR = np.zeros(FLOW_HDR_LEN)
    HDR[F_SURF] = math.inf if surface_z is None else surface_z
    HDR[F_HAS_SURF] = float(surface_z is not None)
    HDR[F_DEPTH] = -1.0 if depth is None else depth
    HDR[F_G] = g
    WAVES = wave_table(waves, depth, g)
    HDR[F_NWAVES] = WAVES.shape[0]
    HDR[F_AMP] = float(np.sum(WAVES[:, W_A]))
    kind = P_UNIFORM if prof is None else (P_POWER if prof.kind == "power" else P_TABLE)
    HDR[F_PKIND] = kind
    HDR[F_EXP] = prof.exponent if kind == P_POWER else 0.0
    HDR[F_STRETCH] = STRETCHING.index(stretching)
    if prof is None:
        PZ, PV = np.zeros(1), np.array(current, dtype=float)[None, :]
    else:
        PZ, PV = prof.velocity_table(current)
    HDR[F_NPROF] = PZ.shape[0]
    ST, SS = (np.zeros(1), np.ones(1)) if sched is None else sched
    HDR[F_NSCHED] = ST.shape[0]
    HDR[F_VARYING] = float(varying)
    HDR[F_CUR : F_CUR + 3] = current
    blocks = (WAVES.ravel(), PZ, PV.ravel(), ST, SS)
    off = FLOW_HDR_LEN
    for col, b in zip((F_OWAVES, F_OPZ, F_OPV, F_OST, F_OSS), blocks, strict=True):
        HDR[col] = off
        off += b.shape[0]
    out = np.concatenate([HDR, *blocks])
    out.setflags(write=False)
    return out


def flow_views(flow: np.ndarray) -> FlowViews:
    """The blocks of a packed flow array as read-only views: header (FLOW_HDR_LEN,), waves
    (m, WAVE_COLS), PZ (k,), PV (k, 3), current (3,), schedule times (j,) and scale (j,)."""
    m, k, j = int(flow[F_NWAVES]), int(flow[F_NPROF]), int(flow[F_NSCHED])
    ow, oz, ov, ot, os_ = (int(flow[c]) for c in (F_OWAVES, F_OPZ, F_OPV, F_OST, F_OSS))
    return FlowViews(
        flow[:FLOW_HDR_LEN],
        flow[ow : ow + m * WAVE_COLS].reshape(m, WAVE_COLS),
        flow[oz : oz + k],
        flow[ov : ov + 3 * k].reshape(k, 3),
        flow[F_CUR : F_CUR + 3],
        flow[ot : ot + j],
        flow[os_ : os_ + j],
    )


#: the packed flow of no environment at all (``pack_flow(None)``)
NO_FLOW = build_flow(None)


def field_mode(env) -> bool:
    """Whether ``env`` needs the field-mode kernels (hydro/field_nb.py): a free surface, waves
    or a current profile."""
    return bool(
        env is not None
        and env.density
        and (env.surface_z is not None or env.waves or env.current_profile is not None)
    )


def _gauss(k: int) -> tuple[np.ndarray, np.ndarray]:
    x, w = np.polynomial.legendre.leggauss(k)
    return 0.5 * (x + 1.0), 0.5 * w


def pack_hydro(model: Model, env) -> tuple:
    """The ``hyd`` tuple (LH, SH, QP, TRE, TCD, ENV, REMAX) of ``model`` in ``env`` (an
    Environment, or None for vacuum: every switch off). REMAX is a fresh writable array."""
    from hydroarm.hydro.drag_coefficient import finite_length_factor

    P = model.packed
    n, m = P.n, P.seg_link.shape[0]
    rho = float(env.density) if env is not None else 0.0
    on = rho > 0.0
    LH = np.zeros((n, LH_LEN))
    SH = np.zeros((m, SH_LEN))
    ENV = np.zeros(ENV_LEN)
    if on:
        ENV[:] = [
            rho,
            float(env.viscosity),
            float(env.drag),
            float(env.buoyancy),
            float(env.added_mass),
            float(env.munk_moment),
            1.0,
            float(field_mode(env)),
        ]
        if env.added_mass:
            LH[:, L_MA : L_MA + 36] = added_mass_matrices(model, rho).reshape(n, 36)
        LH[:, L_MFK : L_MFK + 36] = froude_krylov_matrices(model, rho).reshape(n, 36)
        LH[:, L_RHOV] = rho * P.volume
    LH[:, L_COB : L_COB + 3] = P.cob
    # segments are stored link by link (PackedModel keeps them in link order)
    order = np.argsort(P.seg_link, kind="stable")
    assert np.array_equal(order, np.arange(m)), "PackedModel segments must be in link order"
    for i in range(n):
        idx = np.flatnonzero(P.seg_link == i)
        LH[i, L_S0] = idx[0] if idx.size else 0
        LH[i, L_S1] = idx[-1] + 1 if idx.size else 0
    qp = []
    qoff = 0
    for k in range(m):
        p0, p1 = P.seg_start[k], P.seg_end[k]
        L = float(np.linalg.norm(p1 - p0))
        e = (p1 - p0) / L if L > 0 else np.array([0.0, 0.0, 1.0])
        D = float(P.seg_diameter[k])
        lumped = bool(P.seg_lumped[k])
        npts = 1 if lumped else int(P.seg_points[k] or DEFAULT_POINTS)
        s, w = (np.array([0.5]), np.array([1.0])) if lumped else _gauss(npts)
        qp.append(np.column_stack([s, w]))
        r = SH[k]
        r[S_P0 : S_P0 + 3] = p0
        r[S_E : S_E + 3] = e
        r[S_L] = L
        r[S_D] = D
        r[S_KIND] = float(P.seg_drag_kind[k])
        r[S_CD] = float(P.seg_cd[k])
        r[S_T0], r[S_T1] = P.seg_table[k]
        r[S_KAPPA] = float(finite_length_factor(L / D)) if P.seg_finite[k] and D > 0 else 1.0
        r[S_SKIN] = float(P.seg_skin[k])
        r[S_LUMP] = float(lumped)
        r[S_NPTS] = float(npts)
        r[S_QOFF] = float(qoff)
        qoff += npts
        if on and env.added_mass:
            mA = strip_mass_per_length(e, 0.5 * D, rho, P.seg_ca[k], P.seg_ca_axial[k])
            r[S_LMA : S_LMA + 9] = (L * mA).ravel()
        r[S_MID : S_MID + 3] = 0.5 * (p0 + p1)
        if on and env.viscosity > 0 and D > 0:
            g = D / float(env.viscosity)
            r[S_G], r[S_W1], r[S_W2] = g, 6.8 * g**-0.89, 1.96 * g**-0.5
    QP = np.concatenate(qp) if qp else np.zeros((1, 2))
    TRE = np.ascontiguousarray(P.table_re, dtype=float)
    TCD = np.ascontiguousarray(P.table_cd, dtype=float)
    if TRE.size == 0:
        TRE, TCD = np.ones(1), np.ones(1)
    for a in (LH, SH, QP, TRE, TCD, ENV):
        a.setflags(write=False)
    return (LH, SH, QP, TRE, TCD, ENV, np.zeros(max(m, 1)), pack_flow(env if on else None))


def env_key(env) -> tuple:
    """What of ``env`` the packed arrays depend on (a cache key)."""
    if env is None or not env.density:
        return ("vacuum",)
    return (
        float(env.density),
        float(env.viscosity),
        bool(env.drag),
        bool(env.buoyancy),
        bool(env.added_mass),
        bool(env.munk_moment),
        field_mode(env),
    )


def hydro_arrays(model: Model, env) -> tuple:
    """``pack_hydro(model, env)`` built once per (model, environment values); the REMAX entry
    is fresh on every call, so callers can read what their own call met."""
    key = "hydro.arrays." + repr(env_key(env))
    LH, SH, QP, TRE, TCD, ENV, _, _ = model.derived(key, lambda mdl: pack_hydro(mdl, env))
    flow = pack_flow(env if env is not None and env.density else None)  # cached on env
    return (LH, SH, QP, TRE, TCD, ENV, np.zeros(max(SH.shape[0], 1)), flow)


def _vacuum_constant() -> tuple:
    """The packed fluid of no fluid at all, for the rigid-body kernel entry points (frozen
    into the compiled code as constants; every switch off, so nothing is ever read)."""
    return (
        np.zeros((1, LH_LEN)),
        np.zeros((1, SH_LEN)),
        np.zeros((1, 2)),
        np.ones(1),
        np.ones(1),
        np.zeros(ENV_LEN),
        pack_flow(None),
    )


#: the constant parts of a vacuum ``hyd`` (all but REMAX), for a fluid of none
VACUUM = _vacuum_constant()
