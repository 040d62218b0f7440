"""The comparison in docs/hydrodynamics.md: hydroarm against UUV Simulator's cylinder model and
MuJoCo's two fluid models on the seed arm, recomputed here, so that the doc cannot drift.

MuJoCo is run on the MJCF of benchmarks/mujoco_arm.py; UUV Simulator's cylinder model (Gazebo
plugin, not run here) is evaluated from its published formulas (uuv_gazebo_plugins,
HydrodynamicModel.cc: HMCylinder and HMFossen). Every number of the doc's comparison tables and
of its wavy-sea example is checked, and the claims the text makes about the other models'
structure (MuJoCo: added mass outside the mass matrix, velocity terms only; UUV: strip-theory
added mass about the centre apart from its axial entry) are checked against the codes.
"""

from __future__ import annotations

import contextlib
import io
import re
import sys
import tomllib
from functools import cache
from pathlib import Path

import mujoco
import numpy as np

import hydroarm
from hydroarm.hydro.drag_coefficient import cd_white
from hydroarm.model.build import build_model
from hydroarm.model.loader import resolve_source

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT / "benchmarks"))
from mujoco_arm import mjcf  # noqa: E402

DOC = ROOT / "docs" / "hydrodynamics.md"
Q = np.array([0.3, -0.7, 0.5])
QD = np.array([0.5, -0.4, 0.8])
Z3 = np.zeros(3)
RHO, NU = 1026.0, 1.1892e-6  # seawater 15 °C (ITTC), as Environment.seawater()
SEA = hydroarm.Environment.seawater()
SEED = hydroarm.load_model("seed")
FOREARM = 2  # link index of the forearm
# MuJoCo ellipsoid fluidcoef: blunt drag, slender drag, angular drag, Kutta lift, Magnus lift
DRAG_ONLY = (0.5, 0.25, 1.5, 0.0, 0.0)
KUTTA_ONLY = (0.0, 0.0, 0.0, 1.0, 0.0)
MAGNUS_ONLY = (0.0, 0.0, 0.0, 0.0, 1.0)
NONE = (0.0, 0.0, 0.0, 0.0, 0.0)
# UUV Simulator HMCylinder, L/D = 0.35/0.06 = 5.83: cdCirc 0.99 (4 < L/D <= 7), cdLength 0.82
# (5 < L/D <= 10)
UUV_CD_CIRC, UUV_CD_LENGTH = 0.99, 0.82


# ---------------------------------------------------------------- models and helpers
@cache
def forearm_only() -> hydroarm.Model:
    """The seed with hydrodynamic segments on the forearm only."""
    raw = tomllib.loads(resolve_source("seed").read_text())
    for link in raw["links"]:
        if link["name"] != "forearm":
            link.pop("hydro")
    return build_model(raw, "test:seed-forearm-only")


def mujoco_state(model, only=None, gravcomp=False, **kw):
    """(MjModel, MjData) of ``model`` at the state, after mj_forward; ``only``: a link index
    whose body alone feels the fluid (the others get mass 0, which mj_fluid skips)."""
    kw.setdefault("density", RHO)
    kw.setdefault("viscosity", RHO * NU)
    m = mujoco.MjModel.from_xml_string(mjcf(model, gravcomp=gravcomp, **kw))
    d = mujoco.MjData(m)
    if only is not None:
        for b in range(1, m.nbody):
            if b != only + 1:
                m.body_mass[b] = 0.0
    d.qpos[:] = Q
    d.qvel[:] = QD
    mujoco.mj_forward(m, d)
    return m, d


def mujoco_tau(only=None, **kw) -> np.ndarray:
    """The joint torques against MuJoCo's fluid forces, -qfrc_fluid (N·m)."""
    return -mujoco_state(SEED, only=only, **kw)[1].qfrc_fluid.copy()


def tau_of_wrenches(F: np.ndarray) -> np.ndarray:
    """-Jᵀ F: the torques the joints supply against link wrenches F (n, 6), [n; f] in link
    coordinates about the link origins (by inverse dynamics with and without them)."""
    args = (SEED, Q, QD, Z3)
    return hydroarm.inverse_dynamics(*args, fext=F, friction=False) - hydroarm.inverse_dynamics(
        *args, friction=False
    )


def crf(v: np.ndarray, f: np.ndarray) -> np.ndarray:
    """v ×* f for spatial vectors [ω; v] and [n; f]."""
    return np.r_[np.cross(v[:3], f[:3]) + np.cross(v[3:], f[3:]), np.cross(v[:3], f[3:])]


def shift(c: np.ndarray, wrench_at_c: np.ndarray) -> np.ndarray:
    """A wrench [n; f] about the point c (link coordinates) moved to the link origin."""
    return np.r_[wrench_at_c[:3] + np.cross(c, wrench_at_c[3:]), wrench_at_c[3:]]


@cache
def link_motion():
    """Link twists V and spatial accelerations A (n, 6), link coordinates, at the state."""
    det = hydroarm.inverse_dynamics_details(SEED, Q, QD, Z3)
    return np.asarray(det.link_velocity).reshape(-1, 6), np.asarray(det.link_acceleration).reshape(
        -1, 6
    )


def segment_frame(i: int):
    """Centre c, unit axis e, length L, radius r of link i's (single) segment."""
    P = SEED.packed
    k = int(np.flatnonzero(P.seg_link == i)[0])
    a, b = P.seg_start[k], P.seg_end[k]
    L = float(np.linalg.norm(b - a))
    return 0.5 * (a + b), (b - a) / L, L, 0.5 * float(P.seg_diameter[k])


def diag_inertia_about_centre(e, m_t, m_a, i_t, i_a) -> np.ndarray:
    """6×6 spatial inertia [ang; lin] at a body's centre for an axisymmetric body with axis e:
    transverse / axial added masses m_t, m_a and inertias i_t, i_a."""
    ee = np.outer(e, e)
    M = np.zeros((6, 6))
    M[:3, :3] = i_t * (np.eye(3) - ee) + i_a * ee
    M[3:, 3:] = m_t * (np.eye(3) - ee) + m_a * ee
    return M


# ---------------------------------------------------------------- UUV Simulator, by hand
def uuv_cylinder(axial: bool = True) -> dict[str, np.ndarray]:
    """UUV Simulator's HMCylinder on the forearm (radius 0.03 m, length 0.35 m, axis i, its link
    frame at the cylinder's centre, fluid_density 1026): Fossen's -M_A ν̇ - C_A(ν) ν - D(ν) ν with
    ν̇ the exact body-frame derivative; ``axial=False`` drops its axial added mass ρπr²."""
    V, A = link_motion()
    c, e, L, r = segment_frame(FOREARM)
    assert np.allclose(e, [1.0, 0.0, 0.0])  # the link's x axis: UUV's axis "i"
    w, al = V[FOREARM, :3], A[FOREARM, :3]
    v = V[FOREARM, 3:] + np.cross(w, c)  # the centre's velocity and acceleration
    a = A[FOREARM, 3:] + np.cross(al, c)
    ma_len = RHO * np.pi * r**2 * L  # MaLength
    ma_circ = RHO * np.pi * r**2 if axial else 0.0  # MaCirc (per metre, used as a mass)
    ia = RHO * np.pi * r**2 * L**3 / 12.0  # MaLengthTorque (Schjølberg 1994)
    Ma = np.diag([ma_circ, ma_len, ma_len, 0.0, ia, ia])  # Fossen order [lin; ang]
    nu_, nud = np.r_[v, w], np.r_[a, al]
    added = -Ma @ nud
    p, h = (Ma @ nu_)[:3], (Ma @ nu_)[3:]
    coriolis = np.r_[np.cross(p, w), np.cross(p, v) + np.cross(h, w)]  # -C_A(ν) ν, eq. 6.43
    dq = np.array([UUV_CD_CIRC * np.pi * r**2, UUV_CD_LENGTH * r * L, UUV_CD_LENGTH * r * L])
    damping = np.r_[-0.5 * RHO * dq * np.abs(v) * v, 0.0, 0.0, 0.0]  # DNonLin, no rotation

    def tau(wr):  # [f; g] at the centre, Fossen order -> joint torques
        F = np.zeros((3, 6))
        F[FOREARM] = shift(c, np.r_[wr[3:], wr[:3]])
        return tau_of_wrenches(F)

    return {
        "uuv1.drag": tau(damping),
        "uuv1.am_accel": tau(added),
        "uuv1.am_coriolis": tau(coriolis),
    }


# ---------------------------------------------------------------- all the quoted numbers
@cache
def quoted() -> dict[str, np.ndarray]:
    """Every number of the doc's comparison tables, by key."""
    out: dict[str, np.ndarray] = {}
    for pre, model in (("ha", SEED), ("ha1", forearm_only())):
        b = hydroarm.hydro_breakdown(model, Q, QD, Z3, SEA)
        out[f"{pre}.drag"] = b.drag
        out[f"{pre}.am_accel"] = b.added_mass
        out[f"{pre}.am_coriolis"] = b.added_mass_coriolis
        out[f"{pre}.buoyancy"] = b.buoyancy
        out[f"{pre}.fluid_total"] = b.drag + b.added_mass + b.added_mass_coriolis
    for pre, only in (("mje", None), ("mje1", FOREARM)):
        am = mujoco_tau(only, fluidcoef=NONE, viscosity=0.0)
        out[f"{pre}.added_mass"] = am
        out[f"{pre}.drag"] = mujoco_tau(only, fluidcoef=DRAG_ONLY, viscosity=0.0) - am
        out[f"{pre}.kutta"] = mujoco_tau(only, fluidcoef=KUTTA_ONLY, viscosity=0.0) - am
        out[f"{pre}.magnus"] = mujoco_tau(only, fluidcoef=MAGNUS_ONLY, viscosity=0.0) - am
        out[f"{pre}.viscous"] = mujoco_tau(only, density=0.0)
        out[f"{pre}.total"] = mujoco_tau(only)
    out["mjb.drag"] = mujoco_tau(fluidshape="none", viscosity=0.0)
    out["mjb.viscous"] = mujoco_tau(fluidshape="none", density=0.0)
    out["mjb.total"] = mujoco_tau(fluidshape="none")
    out["mjb1.total"] = mujoco_tau(FOREARM, fluidshape="none")
    # MuJoCo's buoyancy stand-in: gravcomp = ρV/m per body, an upward force at the CoM
    m, d = mujoco_state(SEED, gravcomp=True)
    for i in range(SEED.dof):
        _, _, L, r = segment_frame(i)
        m.body_gravcomp[i + 1] = RHO * np.pi * r**2 * L / SEED.packed.mass[i]
    mujoco.mj_forward(m, d)
    out["mj.gravcomp"] = -d.qfrc_gravcomp.copy()
    out.update(uuv_cylinder())
    out["uuv1.fluid_total"] = sum(out[f"uuv1.{k}"] for k in ("drag", "am_accel", "am_coriolis"))
    out.update(coefficients())
    return out


def coefficients() -> dict[str, np.ndarray]:
    """The forearm's coefficients: (hydroarm, UUV cylinder, MuJoCo ellipsoid), NaN = none."""
    c, e, L, r = segment_frame(FOREARM)
    m, _ = mujoco_state(SEED)
    g = m.geom_fluid.reshape(-1, mujoco.mjNFLUID)[FOREARM]  # virtual mass (6:9), inertia (9:12)
    assert np.allclose(m.geom_size[FOREARM, :2], [r, L / 2])  # semi-axes (r, r, L/2)
    V, _ = link_motion()
    vc = V[FOREARM, 3:] + np.cross(V[FOREARM, :3], c)
    speed = float(np.linalg.norm(vc - (vc @ e) * e))  # normal relative speed at the centre
    re = speed * 2 * r / NU
    strip_mt, strip_it = RHO * np.pi * r**2 * L, RHO * np.pi * r**2 * L**3 / 12
    ell_mt, ell_it = RHO * g[6], RHO * g[9]
    nan = np.nan
    return {
        "c.volume": np.array([np.pi * r**2 * L, np.pi * r**2 * L, 4 / 3 * np.pi * r * r * L / 2]),
        "c.ma_transverse": np.array([strip_mt, strip_mt, ell_mt]),
        "c.ma_axial": np.array([0.0, RHO * np.pi * r**2, RHO * g[8]]),
        "c.ia_transverse": np.array([strip_it, strip_it, ell_it]),
        "c.ia_axial": np.array([0.0, 0.0, RHO * g[11]]),
        "c.ia_joint": np.array(
            [strip_it + strip_mt * (L / 2) ** 2] * 2 + [ell_it + ell_mt * (L / 2) ** 2]
        ),
        "c.re": np.array([re, nan, nan]),
        "c.cd": np.array([float(cd_white(re)), UUV_CD_LENGTH * r / (2 * r), np.pi / 4]),
    }


# ---------------------------------------------------------------- the doc's tables
NUMBER = re.compile(r"-?\d+(?:\.(\d+))?(?:e([+-]?\d+))?")


def doc_rows() -> dict[str, list[str]]:
    """Rows ``| `key` | what | a | b | c |`` of the doc: key -> its three cells."""
    text = DOC.read_text()
    rows: dict[str, list[str]] = {}
    for key, cells in re.findall(r"^\| `([\w.]+)` \| [^|]+ \| (.+) \|$", text, re.M):
        assert key not in rows, f"{key} quoted twice"
        rows[key] = [c.strip().replace("−", "-") for c in cells.split("|")]
    return rows


def agrees(x: float, cell: str) -> bool:
    """Whether the quoted ``cell`` is ``x`` to the digits it shows ("—": no such number)."""
    if cell == "—":
        return bool(np.isnan(x))
    m = NUMBER.fullmatch(cell)
    assert m is not None, cell
    if float(cell) == 0.0:
        return abs(x) < 1e-12
    tol = 0.5 * 10.0 ** (int(m.group(2) or 0) - len(m.group(1) or ""))
    return abs(x - float(cell)) <= tol * (1 + 1e-9)


def test_every_quoted_comparison_number_is_what_the_codes_give():
    rows, nums = doc_rows(), quoted()
    assert set(rows) == set(nums), set(rows) ^ set(nums)
    for key, value in nums.items():
        cells = rows[key]
        assert len(cells) == 3, key
        for x, cell in zip(value, cells, strict=True):
            assert agrees(float(x), cell), (key, value, cells)
            if not key.startswith("c.") and float(cell) != 0.0:
                assert len(cell.split(".")[1]) == 6, (key, cell)  # torques to 1e-6 N·m


def test_number_agreement_rule_can_fail():
    assert agrees(0.4253057, "0.425306") and not agrees(0.4253067, "0.425306")
    assert agrees(9.89602e-4, "9.8960e-4") and not agrees(9.8966e-4, "9.8960e-4")
    assert agrees(12557.6, "12558") and not agrees(12556.9, "12558")
    assert agrees(1e-16, "0") and not agrees(1e-9, "0")
    assert agrees(float("nan"), "—") and not agrees(1.0, "—")


def test_the_doc_quotes_the_state_and_fluid_it_computes_with():
    text = DOC.read_text()
    assert "q = (0.3, −0.7, 0.5) rad, q̇ = (0.5, −0.4, 0.8) rad/s, q̈ = 0" in text
    assert "viscosity = ρν = 1.2201e-3 Pa·s" in text
    assert abs(RHO * NU - 1.2201e-3) < 5e-8
    assert (SEA.density, SEA.viscosity) == (RHO, NU)


def test_mujoco_components_add_up_and_are_what_qfrc_passive_holds():
    n = quoted()
    for pre in ("mje", "mje1"):
        parts = sum(n[f"{pre}.{k}"] for k in ("added_mass", "drag", "kutta", "magnus", "viscous"))
        np.testing.assert_allclose(parts, n[f"{pre}.total"], rtol=0, atol=1e-12)
    np.testing.assert_allclose(n["mjb.drag"] + n["mjb.viscous"], n["mjb.total"], atol=1e-12)
    _, d = mujoco_state(SEED)  # no gravcomp, no springs: passive = damper + fluid
    np.testing.assert_allclose(d.qfrc_passive - d.qfrc_damper, d.qfrc_fluid, rtol=0, atol=1e-14)


def test_mujoco_added_mass_is_outside_the_mass_matrix():
    """The fluid leaves MuJoCo's mass matrix alone; hydroarm adds M_A to it."""
    m0, d0 = mujoco_state(SEED, density=0.0, viscosity=0.0)
    m1, d1 = mujoco_state(SEED)
    M0, M1 = np.zeros((3, 3)), np.zeros((3, 3))
    mujoco.mj_fullM(m0, d0, M0)
    mujoco.mj_fullM(m1, d1, M1)
    np.testing.assert_array_equal(M0, M1)
    np.testing.assert_allclose(M1, hydroarm.mass_matrix(SEED, Q), rtol=0, atol=1e-12)
    assert not np.allclose(hydroarm.mass_matrix(SEED, Q, env=SEA), M1, atol=1e-3)


def test_mujoco_ellipsoid_added_mass_is_the_kirchhoff_velocity_term_only():
    """MuJoCo's added-mass torques equal -Jᵀ(v ×* M_A v) with the ellipsoids' virtual masses
    and inertias at the geom centres, with no acceleration term (q̈ = 0 still has J̇q̇)."""
    m, _ = mujoco_state(SEED)
    coef = m.geom_fluid.reshape(-1, mujoco.mjNFLUID)
    V, _ = link_motion()
    F = np.zeros((3, 6))
    for i in range(SEED.dof):
        c, e, _, _ = segment_frame(i)
        g = RHO * coef[i]
        M = diag_inertia_about_centre(e, g[6], g[8], g[9], g[11])  # geom z = the axis
        vc = np.r_[V[i, :3], V[i, 3:] + np.cross(V[i, :3], c)]
        F[i] = shift(c, -crf(vc, M @ vc))
    np.testing.assert_allclose(tau_of_wrenches(F), quoted()["mje.added_mass"], atol=1e-12)
    # and hydroarm's velocity term alone, with its own M_A, is its added_mass_coriolis
    assert not np.allclose(quoted()["mje.added_mass"], quoted()["ha.am_coriolis"], atol=1e-3)


def test_uuv_cylinder_added_mass_is_strip_theory_except_its_axial_entry():
    """Without its axial entry ρπr², UUV's cylinder M_A (about the centre) is hydroarm's
    strip-theory M_A of the forearm: the same Fossen/Kirchhoff torques to round-off."""
    u, n = uuv_cylinder(axial=False), quoted()
    np.testing.assert_allclose(u["uuv1.am_accel"], n["ha1.am_accel"], rtol=0, atol=1e-12)
    np.testing.assert_allclose(u["uuv1.am_coriolis"], n["ha1.am_coriolis"], rtol=0, atol=1e-12)
    assert not np.allclose(n["uuv1.am_coriolis"], n["ha1.am_coriolis"], atol=1e-3)


def test_forearm_only_parts_are_part_of_the_whole():
    """The forearm-only runs are the forearm's share: the joint-3 torques come from the forearm
    alone, so they equal the whole arm's."""
    n = quoted()
    for a, b in (("ha1", "ha"), ("mje1", "mje"), ("mjb1", "mjb")):
        for key in ("drag", "total", "am_accel", "am_coriolis", "added_mass"):
            if f"{a}.{key}" in n:
                assert abs(n[f"{a}.{key}"][2] - n[f"{b}.{key}"][2]) < 1e-12, (a, key)
                assert not np.allclose(n[f"{a}.{key}"][:2], n[f"{b}.{key}"][:2], atol=1e-4)


# ---------------------------------------------------------------- the wavy-sea example
def test_wavy_sea_example_prints_what_the_doc_shows():
    text = DOC.read_text()
    block = re.search(
        r"### Example: a wavy sea\n.*?```python\n(.*?)```\n+```text\n(.*?)```", text, re.S
    )
    assert block is not None
    code, shown = block.group(1), block.group(2)
    buf = io.StringIO()
    with contextlib.redirect_stdout(buf):
        exec(compile(code, "docs/hydrodynamics.md", "exec"), {})  # our own doc, not user input
    assert buf.getvalue() == shown


# ---------------------------------------------------------------- the numbers in the prose
def minus(x: float, fmt: str) -> str:
    return format(x, fmt).replace("-", "−")


def test_the_prose_numbers_follow_from_the_codes():
    text = " ".join(DOC.read_text().split())  # line breaks as spaces
    n = quoted()
    mt, ma_uuv, mt_ell = (n["c.ma_transverse"][0], n["c.ma_axial"][1], n["c.ma_transverse"][2])
    said = [
        f"({ma_uuv / mt:.1f} times the transverse added mass",
        f"({100 * mt_ell / mt:.0f} %)",
        f"{minus(n['ha1.am_coriolis'][1], '.6f')} N·m of velocity terms at joint 2",
        f"−{n['uuv1.am_coriolis'][1] * -1:.6f} against",
    ]
    r = n["mje.added_mass"][:2] / n["ha.am_coriolis"][:2]
    said.append(f"{100 * r.min():.0f}–{100 * r.max():.0f} % of hydroarm's at joints 1 and 2")
    lift = n["mje.kutta"][0] + n["mje.magnus"][0]
    said.append(f"add {lift:.6f} N·m at joint 1 of the whole arm")
    said.append(f"{100 * lift / n['ha.drag'][0]:.0f} % of hydroarm's drag there")
    e = np.abs(n["mje.total"][1:] / n["ha.fluid_total"][1:])
    b = np.abs(n["mjb.total"][1:] / n["ha.fluid_total"][1:])
    said.append(
        f"{100 * e.min():.0f}–{100 * e.max():.0f} % of hydroarm's (ellipsoid) and "
        f"{100 * b.min():.0f}–{100 * b.max():.0f} % (inertia box)"
    )
    diff = n["mj.gravcomp"][1:] - n["ha.buoyancy"][1:]
    assert abs(diff[0] - diff[1]) < 1e-9  # the forearm's CoM/CoB offset, seen by both joints
    said.append(f"joints 2 and 3 get {minus(diff[0], '.6f')} N·m more")
    visc = max(np.abs(n["mje.viscous"]).max(), np.abs(n["mjb.viscous"]).max())
    mant, ex = f"{visc:.1e}".split("e")
    said.append(f"Stokes terms are {mant}e{int(ex)} N·m at most here")
    m, _ = mujoco_state(SEED, fluidshape="none")
    Ib, mb = m.body_inertia[FOREARM + 1], m.body_mass[FOREARM + 1]
    box = np.sqrt(6 * (Ib.sum() - 2 * Ib) / mb)  # full edge lengths of the inertia box
    box = np.sort(box)[::-1]
    said.append(f"a {box[0]:.2f} m × {box[1]:.3f} m × {box[2]:.3f} m box")
    ratio = n["c.volume"][2] / n["c.volume"][0]
    assert abs(ratio - 2 / 3) < 1e-12
    said.append("inscribed, 2/3 of its volume")
    for s in said:
        assert s in text, s


def test_the_constants_the_doc_states_are_the_codes():
    from hydroarm.hydro.surface import CLIP_ITERATIONS
    from hydroarm.hydro.waves import MAX_WAVES, fenton_start, wave_number

    text = " ".join(DOC.read_text().split())
    assert f"from {CLIP_ITERATIONS} fixed-point steps (`CLIP_ITERATIONS`)" in text
    assert f"at most {MAX_WAVES};" in text
    assert f"(1/2)^(1/7) u_c = {0.5 ** (1 / 7):.3f} u_c at mid depth" in text
    y = np.logspace(-3, 3, 400)  # Fenton & McKee's start, within 1.7 %
    x = wave_number(np.sqrt(y * 9.81), 1.0) * 1.0
    assert np.max(np.abs(fenton_start(y) / x - 1)) < 0.017
    assert "(within 1.7 %)" in text


def test_new_tables_do_not_shadow_the_worked_example_rows():
    """tests/test_docs_examples.py reads the worked example as a dict of the ``| name | ... |``
    rows of the whole file, the last row of a name winning: for every effect name that last row
    must be the worked example's."""
    text = DOC.read_text()
    lo, hi = text.index("### Worked example"), text.index("## How it is checked")
    last = {}
    for m in re.finditer(r"^\| \**(\w+)\** \| .+ \|$", text, re.M):
        last[m.group(1)] = m.start()
    for name in hydroarm.HydroBreakdown.__dataclass_fields__:
        assert lo < last[name] < hi, name
