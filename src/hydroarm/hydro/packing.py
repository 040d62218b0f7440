"""The packed flow field, the one flat array the compiled flow (hydro/flow_nb.py,
hydro/surface.py) reads: ``pack_flow``, its ``F_*`` header and ``flow_views``; and what the
fluid's packing (hydro/fluid_arrays.py ``pack_fluid``) shares with its callers: ``field_mode``
(whether the stage works in field mode), ``env_key`` (the cache key of the packed fluid) and
``DEFAULT_POINTS``.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING, NamedTuple

import numpy as np

from hydroarm.hydro.profiles import P_POWER, P_TABLE, P_UNIFORM
from hydroarm.hydro.waves import STRETCHING, W_A, WAVE_COLS, wave_table

if TYPE_CHECKING:
    from hydroarm.hydro.environment import Environment

#: Gauss-Legendre points per strip-theory segment unless the model file says otherwise; chosen
#: so that ‖τ_N − τ_200‖/‖τ_200‖ ≤ 0.5 % over random seed-arm states (tests/test_hydro_*.py)
DEFAULT_POINTS = 6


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
    """Whether ``env`` needs the fluid stage's field mode (hydro/stage_nb.py): a free surface,
    waves or a current profile."""
    return bool(
        env is not None
        and env.density
        and (env.surface_z is not None or env.waves or env.current_profile is not None)
    )


def env_key(env) -> tuple:
    """What of ``env`` the packed fluid's model part depends on (a cache key)."""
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
