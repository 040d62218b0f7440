"""A model in an environment, packed for the fluid stage (hydro/stage_nb.py): ``FluidModel``.

``pack_fluid(model, env)`` gives ONE flat, writable float64 buffer FB; ``fluid_model(FB)``
(compiled) gives the ``FluidModel`` of named views into it. This module is the only place
with offsets into FB: a header (``H_*``: the counts n links, m segments, Q Gauss points, t
drag-table rows, the flow's length, then the start of every field), the model's fields, the
stage's scratch and the packed flow (hydro/packing.py ``pack_flow``, its ``F_*`` header).

Fields (float64; link fields in link i's frame, about its origin, [ω; v] order):

=========  ============  ======  ==========================================================
field      shape         unit    meaning
=========  ============  ======  ==========================================================
MA         (n, 6, 6)     kg...   added mass M_A of the whole link (0 with added mass off)
MFK        (n, 6, 6)     kg...   Froude-Krylov inertia M_FK (the displaced water's)
rhoV       (n,)          kg      ρ V, the displaced water's mass (buoyancy_volume included)
cob        (n, 3)        m       centre of buoyancy (buoyancy_center included)
seg0/seg1  (n,)          -       link i's segments are [seg0, seg1) (float-coded ints)
p0, e      (m, 3)        m, -    segment start and unit axis, its link's frame
L, D       (m,)          m       segment length and diameter
kind, cd   (m,)          -       C_d kind (0 white, 1 cheng, 2 constant, 3 table), constant C_d
t0, t1     (m,)          -       the segment's rows [t0, t1) of TRE/TCD
kappa      (m,)          -       finite-length factor κ(L/D) (1 unless on)
skin       (m,)          -       axial skin-friction coefficient C_f
lumped     (m,)          -       1: one drag point at the middle
npts, qoff (m,)          -       Gauss points of the segment, its first row of QP
LmA        (m, 3, 3)     kg      L m'_A, the segment's strip added mass (0 with it off)
mid        (m, 3)        m       segment midpoint
wg         (m,)          s/m     g = D/ν (0 without viscosity), Re = g |w_n|
w1, w2     (m,)          -       White's 6.8 g^-0.89 and 1.96 g^-0.5
QP         (Q, 2)        -       Gauss-Legendre fractions of the length in [0, 1], weights
TRE, TCD   (t,)          -       every drag table's Reynolds numbers and C_d, flat
ENV        (ENV_LEN,)    -       ρ (kg/m³) | ν (m²/s) | switches drag, buoyancy, added
                                 mass, Munk moment, fluid on, field mode (0/1) (``E_*``)
REMAX      (m,)          -       largest Reynolds number each segment met (the stage writes)
Rw, pw     (n,3,3), (n,3) -, m   scratch: link poses (world in field mode, else mounting frame)
uw, duw    (3,)          m/s...  scratch: flow velocity, acceleration at a point, world
ul, dul    (3,)          m/s...  scratch: the same in link coordinates
x6, y6     (6,)          -       scratch
TT         (NTERMS, 6)   N, N·m  scratch: one link's wrench by term (hydro/stage_nb.py T_*)
PP         (NPOWER,)     W       scratch: one link's powers (hydro/stage_nb.py P_*)
FLOW       (nflow,)      -       the packed flow field (hydro/packing.py pack_flow)
=========  ============  ======  ==========================================================

The scratch makes FB one per thread: ``pack_fluid`` returns a fresh copy on every call
(the read-only model part is built once per model and environment key and kept on the
model). Physics inputs: hydro/added_mass.py (added_mass_matrices, froude_krylov_matrices,
strip_mass_per_length), hydro/drag_coefficient.py finite_length_factor, Gauss-Legendre points.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, NamedTuple

import numpy as np

from hydroarm.hydro.packing import (
    DEFAULT_POINTS,
    NO_FLOW,
    env_key,
    field_mode,
    pack_flow,
)
from hydroarm.jit import views
from hydroarm.model.model import Model
from hydroarm.spatial_nb import carve

if TYPE_CHECKING:
    from hydroarm.hydro.environment import Environment

#: ENV entries: ρ | ν | drag on | buoyancy on | added mass on | Munk moment on | fluid on
#: | field mode (free surface, waves or a current profile)
E_RHO, E_NU, E_DRAG, E_BUOY, E_AM, E_MUNK, E_ON, E_FIELD = range(8)
ENV_LEN = 8
#: the stage's terms and powers (hydro/stage_nb.py), sized here for the scratch
NTERMS = 5
NPOWER = 3

#: header: counts, then each field's start (FB index)
H_N, H_M, H_NQ, H_NT, H_NF = range(5)
(
    H_MA, H_MFK, H_RHOV, H_COB, H_SEG0, H_SEG1,
    H_P0, H_E, H_L, H_D, H_KIND, H_CD, H_T0, H_T1, H_KAPPA, H_SKIN, H_LUMPED, H_NPTS, H_QOFF,
    H_LMA, H_MID, H_WG, H_W1, H_W2,
    H_QP, H_TRE, H_TCD, H_ENV,
    H_REMAX, H_RW, H_PW, H_UW, H_DUW, H_UL, H_DUL, H_X6, H_Y6, H_TT, H_PP,
    H_FLOW,
) = range(5, 45)  # fmt: skip
HDR_LEN = 45


class FluidModel(NamedTuple):
    """Named views into a packed fluid buffer FB (module docstring: frame, shape, unit)."""

    MA: np.ndarray
    MFK: np.ndarray
    rhoV: np.ndarray  # noqa: N815 (ρV, the name of the formulas)
    cob: np.ndarray
    seg0: np.ndarray
    seg1: np.ndarray
    p0: np.ndarray
    e: np.ndarray
    L: np.ndarray
    D: np.ndarray
    kind: np.ndarray
    cd: np.ndarray
    t0: np.ndarray
    t1: np.ndarray
    kappa: np.ndarray
    skin: np.ndarray
    lumped: np.ndarray
    npts: np.ndarray
    qoff: np.ndarray
    LmA: np.ndarray
    mid: np.ndarray
    wg: np.ndarray
    w1: np.ndarray
    w2: np.ndarray
    QP: np.ndarray
    TRE: np.ndarray
    TCD: np.ndarray
    ENV: np.ndarray
    REMAX: np.ndarray
    Rw: np.ndarray
    pw: np.ndarray
    uw: np.ndarray
    duw: np.ndarray
    ul: np.ndarray
    dul: np.ndarray
    x6: np.ndarray
    y6: np.ndarray
    TT: np.ndarray
    PP: np.ndarray
    FLOW: np.ndarray


def _shapes(n: int, m: int, nq: int, nt: int) -> tuple[tuple[int, tuple[int, ...]], ...]:
    """(header index, shape) of every field but FLOW, in buffer order."""
    return (
        (H_MA, (n, 6, 6)), (H_MFK, (n, 6, 6)), (H_RHOV, (n,)), (H_COB, (n, 3)),
        (H_SEG0, (n,)), (H_SEG1, (n,)),
        (H_P0, (m, 3)), (H_E, (m, 3)), (H_L, (m,)), (H_D, (m,)), (H_KIND, (m,)), (H_CD, (m,)),
        (H_T0, (m,)), (H_T1, (m,)), (H_KAPPA, (m,)), (H_SKIN, (m,)), (H_LUMPED, (m,)),
        (H_NPTS, (m,)), (H_QOFF, (m,)), (H_LMA, (m, 3, 3)), (H_MID, (m, 3)), (H_WG, (m,)),
        (H_W1, (m,)), (H_W2, (m,)),
        (H_QP, (nq, 2)), (H_TRE, (nt,)), (H_TCD, (nt,)), (H_ENV, (ENV_LEN,)),
        (H_REMAX, (m,)), (H_RW, (n, 3, 3)), (H_PW, (n, 3)), (H_UW, (3,)), (H_DUW, (3,)),
        (H_UL, (3,)), (H_DUL, (3,)), (H_X6, (6,)), (H_Y6, (6,)), (H_TT, (NTERMS, 6)),
        (H_PP, (NPOWER,)),
    )  # fmt: skip


def _layout(n: int, m: int, nq: int, nt: int) -> tuple[np.ndarray, dict[int, np.ndarray]]:
    """A zero buffer (header filled, FLOW not yet appended) and NumPy views of its fields."""
    shapes = _shapes(n, m, nq, nt)
    size = HDR_LEN + sum(int(np.prod(s)) for _, s in shapes)
    buf = np.zeros(size)
    buf[[H_N, H_M, H_NQ, H_NT]] = n, m, nq, nt
    views = {}
    off = HDR_LEN
    for h, s in shapes:
        buf[h] = off
        k = int(np.prod(s))
        views[h] = buf[off : off + k].reshape(s)
        off += k
    buf[H_FLOW] = off
    return buf, views


def _gauss(k: int) -> tuple[np.ndarray, np.ndarray]:
    x, w = np.polynomial.legendre.leggauss(k)
    return 0.5 * (x + 1.0), 0.5 * w


def build_fluid(model: Model, env: Environment | None) -> np.ndarray:
    """The model part of FB (header, fields, zero scratch; no FLOW), read-only: what
    ``pack_fluid`` copies. ``env`` None or of zero density: every switch off."""
    from hydroarm.hydro.added_mass import (
        added_mass_matrices,
        froude_krylov_matrices,
        strip_mass_per_length,
    )
    from hydroarm.hydro.drag_coefficient import finite_length_factor

    P = model.packed
    n, m = P.n, P.seg_link.shape[0]
    rho = float(env.density) if env is not None else 0.0
    on = rho > 0.0
    assert np.array_equal(np.argsort(P.seg_link, kind="stable"), np.arange(m)), (
        "PackedModel segments must be in link order"
    )
    qp = []
    for k in range(m):
        lumped = bool(P.seg_lumped[k])
        npts = 1 if lumped else int(P.seg_points[k] or DEFAULT_POINTS)
        s, w = (np.array([0.5]), np.array([1.0])) if lumped else _gauss(npts)
        qp.append(np.column_stack([s, w]))
    QP = np.concatenate(qp) if qp else np.zeros((1, 2))
    TRE = np.ascontiguousarray(P.table_re, dtype=float)
    TCD = np.ascontiguousarray(P.table_cd, dtype=float)
    if TRE.size == 0:
        TRE, TCD = np.ones(1), np.ones(1)
    buf, f = _layout(n, m, QP.shape[0], TRE.shape[0])
    f[H_QP][:] = QP
    f[H_TRE][:] = TRE
    f[H_TCD][:] = TCD
    if on:
        f[H_ENV][:] = [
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
            f[H_MA][:] = added_mass_matrices(model, rho)
        f[H_MFK][:] = froude_krylov_matrices(model, rho)
        f[H_RHOV][:] = rho * P.volume
    f[H_COB][:] = P.cob
    for i in range(n):
        idx = np.flatnonzero(P.seg_link == i)
        f[H_SEG0][i] = idx[0] if idx.size else 0
        f[H_SEG1][i] = idx[-1] + 1 if idx.size else 0
    qoff = 0
    for k in range(m):
        p0, p1 = P.seg_start[k], P.seg_end[k]
        L = float(np.linalg.norm(p1 - p0))
        e = (p1 - p0) / L if L > 0 else np.array([0.0, 0.0, 1.0])
        D = float(P.seg_diameter[k])
        f[H_P0][k] = p0
        f[H_E][k] = e
        f[H_L][k] = L
        f[H_D][k] = D
        f[H_KIND][k] = float(P.seg_drag_kind[k])
        f[H_CD][k] = float(P.seg_cd[k])
        f[H_T0][k], f[H_T1][k] = P.seg_table[k]
        f[H_KAPPA][k] = float(finite_length_factor(L / D)) if P.seg_finite[k] and D > 0 else 1.0
        f[H_SKIN][k] = float(P.seg_skin[k])
        f[H_LUMPED][k] = float(P.seg_lumped[k])
        npts = qp[k].shape[0]
        f[H_NPTS][k] = float(npts)
        f[H_QOFF][k] = float(qoff)
        qoff += npts
        if on and env.added_mass:
            mA = strip_mass_per_length(e, 0.5 * D, rho, P.seg_ca[k], P.seg_ca_axial[k])
            f[H_LMA][k] = L * mA
        f[H_MID][k] = 0.5 * (p0 + p1)
        if on and env.viscosity > 0 and D > 0:
            g = D / float(env.viscosity)
            f[H_WG][k], f[H_W1][k], f[H_W2][k] = g, 6.8 * g**-0.89, 1.96 * g**-0.5
    buf.setflags(write=False)
    return buf


def _with_flow(part: np.ndarray, flow: np.ndarray) -> np.ndarray:
    """A fresh writable FB: the model part ``part`` then the packed flow ``flow``."""
    k = part.shape[0]
    FB = np.empty(k + flow.shape[0])
    FB[:k] = part
    FB[k:] = flow
    FB[H_NF] = flow.shape[0]
    return FB


def pack_fluid(model: Model, env: Environment | None) -> np.ndarray:
    """FB of ``model`` in ``env`` (None: vacuum, every switch off): a fresh writable buffer
    (its scratch and REMAX zero) on every call; the model part is built once per model and
    environment key (hydro/packing.py env_key), the flow once per environment."""
    on = env is not None and bool(env.density)
    key = "hydro.fluid." + repr(env_key(env))
    part = model.derived(key, lambda mdl: build_fluid(mdl, env if on else None))
    return _with_flow(part, pack_flow(env if on else None))


def constant_added_mass(model: Model, env: Environment | None) -> np.ndarray | None:
    """The added mass M_A (n, 6, 6) to fold into the arm's inertias (``I_extra`` of the arm's
    packing) when it is constant: water, added mass on, not field mode; else None (the stage
    writes the wetted part per state, or there is none)."""
    if env is None or not env.density or not env.added_mass or field_mode(env):
        return None
    FB = pack_fluid(model, env)
    return FB[int(FB[H_MA]) : int(FB[H_MA]) + 36 * model.dof].reshape(model.dof, 6, 6).copy()


def remax(FB: np.ndarray) -> np.ndarray:
    """REMAX (m,) of FB, a view: the largest Reynolds number each segment met (the stage
    writes it)."""
    o = int(FB[H_REMAX])
    return FB[o : o + int(FB[H_M])]


@views
def fluid_model(FB):
    """The FluidModel of named views into FB (``pack_fluid``). Inlined into its caller
    (hydroarm.jit.views): called in a ``kernel``, its views cost no reference counts."""
    n, m, nq, nt, nf = int(FB[H_N]), int(FB[H_M]), int(FB[H_NQ]), int(FB[H_NT]), int(FB[H_NF])
    return FluidModel(
        carve(FB, int(FB[H_MA]), (n, 6, 6)),
        carve(FB, int(FB[H_MFK]), (n, 6, 6)),
        carve(FB, int(FB[H_RHOV]), (n,)),
        carve(FB, int(FB[H_COB]), (n, 3)),
        carve(FB, int(FB[H_SEG0]), (n,)),
        carve(FB, int(FB[H_SEG1]), (n,)),
        carve(FB, int(FB[H_P0]), (m, 3)),
        carve(FB, int(FB[H_E]), (m, 3)),
        carve(FB, int(FB[H_L]), (m,)),
        carve(FB, int(FB[H_D]), (m,)),
        carve(FB, int(FB[H_KIND]), (m,)),
        carve(FB, int(FB[H_CD]), (m,)),
        carve(FB, int(FB[H_T0]), (m,)),
        carve(FB, int(FB[H_T1]), (m,)),
        carve(FB, int(FB[H_KAPPA]), (m,)),
        carve(FB, int(FB[H_SKIN]), (m,)),
        carve(FB, int(FB[H_LUMPED]), (m,)),
        carve(FB, int(FB[H_NPTS]), (m,)),
        carve(FB, int(FB[H_QOFF]), (m,)),
        carve(FB, int(FB[H_LMA]), (m, 3, 3)),
        carve(FB, int(FB[H_MID]), (m, 3)),
        carve(FB, int(FB[H_WG]), (m,)),
        carve(FB, int(FB[H_W1]), (m,)),
        carve(FB, int(FB[H_W2]), (m,)),
        carve(FB, int(FB[H_QP]), (nq, 2)),
        carve(FB, int(FB[H_TRE]), (nt,)),
        carve(FB, int(FB[H_TCD]), (nt,)),
        carve(FB, int(FB[H_ENV]), (ENV_LEN,)),
        carve(FB, int(FB[H_REMAX]), (m,)),
        carve(FB, int(FB[H_RW]), (n, 3, 3)),
        carve(FB, int(FB[H_PW]), (n, 3)),
        carve(FB, int(FB[H_UW]), (3,)),
        carve(FB, int(FB[H_DUW]), (3,)),
        carve(FB, int(FB[H_UL]), (3,)),
        carve(FB, int(FB[H_DUL]), (3,)),
        carve(FB, int(FB[H_X6]), (6,)),
        carve(FB, int(FB[H_Y6]), (6,)),
        carve(FB, int(FB[H_TT]), (NTERMS, 6)),
        carve(FB, int(FB[H_PP]), (NPOWER,)),
        carve(FB, int(FB[H_FLOW]), (nf,)),
    )


@views
def fluid_env(FB):
    """FB's ENV (ENV_LEN,) (the E_* switches and constants), a view; inlined into its caller."""
    return carve(FB, int(FB[H_ENV]), (ENV_LEN,))


def field_switch(FB: np.ndarray) -> np.bool_ | None:
    """The ``field`` argument of the fluid stage and of every plant kernel for the fluid FB:
    ``np.True_`` when its fluid is on in field mode, else None. Numba compiles a kernel once
    per argument type and drops the branch ``field is not None`` when it is None, so a run
    without a surface, waves or a current profile never compiles the stage's field path
    (about a quarter of the first run's compile time). A kernel passed None for a field-mode
    FB writes NaN into the wrench (the public API's finiteness checks then refuse it)."""
    env = FB[int(FB[H_ENV]) : int(FB[H_ENV]) + ENV_LEN]
    return np.True_ if env[E_ON] != 0.0 and env[E_FIELD] != 0.0 else None


def _no_fluid() -> np.ndarray:
    """FB of no fluid at all: no links, no segments, every switch off (the stage returns at
    once, whatever the arm)."""
    part, _ = _layout(0, 0, 1, 1)
    return _with_flow(part, NO_FLOW)


#: the vacuum FB: pass it (never written: the stage returns before touching it) for no fluid
NO_FLUID = _no_fluid()
