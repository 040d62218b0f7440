"""Closed-form dynamics with SymPy (hydroarm.dynamics.symbolic, ``hydroarm derive``): the
lambdified M, C, G, τ agree with CRBA/RNEA/Christoffel C and Pinocchio to 1e-10; symbolic
identities; LaTeX; the command line; the worked example of docs/symbolic-dynamics.md."""

from __future__ import annotations

import json
import re
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest
import sympy as sp
from click.testing import CliRunner
from sympy.parsing.sympy_parser import parse_expr, rationalize, standard_transformations

import hydroarm
from hydroarm.cli import cli
from hydroarm.dynamics.lagrange import inverse_dynamics_lagrange, lagrange_terms
from hydroarm.dynamics.symbolic import derive_dynamics, exact_number
from hydroarm.kinematics.symbolic import link_transforms_symbolic
from hydroarm.model.random import random_model
from hydroarm.validation import InputError

ROOT = Path(__file__).resolve().parents[1]
DOC = ROOT / "docs" / "symbolic-dynamics.md"
SEED = hydroarm.load_model("seed")
#: Small random arms with a prismatic joint (and armature, payload, skew axes, a base pose).
PRISMATIC_ARMS = {
    "origin-prismatic+mdh-2": dict(n=2, seed=0, prismatic=0.5, armature=True),
    "prismatic-origin+dh+dh-payload-3": dict(n=3, seed=2, prismatic=0.3, payload=True),
}


def _states(n: int, seed: int, k: int = 5):
    rng = np.random.default_rng(seed)
    for _ in range(k):
        yield rng.uniform(-2, 2, n), rng.uniform(-2, 2, n), rng.uniform(-3, 3, n)


def assert_close(got, ref, what: str = "") -> None:
    """|got − ref| ≤ 1e-10 · max(1, |ref|) entrywise."""
    got, ref = np.asarray(got, dtype=float), np.asarray(ref, dtype=float)
    assert got.shape == ref.shape, what
    tol = 1e-10 * np.maximum(1.0, np.abs(ref))
    bad = np.abs(got - ref) > tol
    assert not bad.any(), f"{what}: max error {np.max(np.abs(got - ref)):.3g}\n{got}\n{ref}"


@pytest.fixture(scope="module")
def seed_sd():
    """The seed arm's derivation, once per module, and its wall time (s)."""
    t0 = time.perf_counter()
    sd = derive_dynamics(SEED)
    return sd, time.perf_counter() - t0


@pytest.fixture(scope="module")
def seed_num(seed_sd):
    return seed_sd[0].numeric()


@pytest.fixture(scope="module", params=list(PRISMATIC_ARMS), ids=list(PRISMATIC_ARMS))
def prismatic_arm(request):
    model = random_model(**PRISMATIC_ARMS[request.param])
    return model, derive_dynamics(model, friction=True)


# --- the seed arm ----------------------------------------------------------------------------


def test_seed_derives_in_under_a_minute(seed_sd):
    sd, wall = seed_sd
    assert wall < 60.0, f"the seed arm took {wall:.1f} s"
    assert 0.0 < sd.seconds <= wall
    assert sd.dof == 3 and sd.model_name == "seed" and sd.simplified and not sd.friction
    assert [str(s) for s in sd.q] == ["q1", "q2", "q3"]
    assert [str(s) for s in sd.qdd] == ["qdd1", "qdd2", "qdd3"]
    assert sd.M.shape == (3, 3) and sd.C.shape == (3, 3)
    assert sd.G.shape == (3, 1) and sd.tau.shape == (3, 1)
    assert sd.parameters == {}
    # numbers were substituted: the only free symbols are the state's
    state = set(sd.q) | set(sd.qd) | set(sd.qdd)
    assert sd.tau.free_symbols <= state and sd.M.free_symbols <= set(sd.q)


def test_seed_numeric_agrees_with_rnea_crba_and_coriolis(seed_sd, seed_num):
    f = seed_num
    for q, qd, qdd in _states(3, 1):
        assert_close(f.M(q), hydroarm.mass_matrix(SEED, q), "M")
        C = hydroarm.coriolis_matrix(SEED, q, qd)
        assert_close(f.C(q, qd), C, "C")
        assert_close(f.C(q, qd) @ qd, C @ qd, "C qd")
        assert_close(f.G(q), hydroarm.gravity_torque(SEED, q), "G")
        ref = hydroarm.inverse_dynamics(SEED, q, qd, qdd, friction=False)
        assert_close(f.tau(q, qd, qdd), ref, "tau")
    # and at a configuration with exact zeros (singular, arm straight up)
    q = np.array([0.0, np.pi / 2, 0.0])
    assert_close(f.G(q), hydroarm.gravity_torque(SEED, q), "G upright")


def test_seed_coriolis_matrix_equals_pinocchio(seed_num, tmp_path):
    """Entry by entry against Pinocchio's computeCoriolisMatrix (Christoffel), not only C q̇."""
    import pinocchio as pin

    path = tmp_path / "seed.urdf"
    hydroarm.export_urdf(SEED, path)
    pm = pin.buildModelFromUrdf(str(path))
    pd = pm.createData()
    for q, qd, _ in _states(3, 2, k=3):
        assert_close(seed_num.C(q, qd), pin.computeCoriolisMatrix(pm, pd, q, qd), "C vs pin")
        assert_close(seed_num.M(q), pin.crba(pm, pd, q), "M vs pin")


def test_seed_symbolic_identities(seed_sd):
    sd = seed_sd[0]
    M, C, G, q, qd, qdd = sd.M, sd.C, sd.G, sd.q, sd.qd, sd.qdd
    assert sp.simplify(M - M.T) == sp.zeros(3, 3)
    # Ṁ = C + Cᵀ (so Ṁ − 2C is skew): the Christoffel factorisation
    Mdot = sum((M.diff(q[l]) * qd[l] for l in range(3)), sp.zeros(3, 3))
    assert sp.simplify(Mdot - C - C.T) == sp.zeros(3, 3)
    # τ as eq. (24) is M q̈ + C q̇ + G
    rhs = M @ sp.Matrix(qdd) + C @ sp.Matrix(qd) + G
    assert sp.simplify(sd.tau - rhs) == sp.zeros(3, 1)
    # the structure of a yaw-pitch-pitch arm: yaw decoupled, no gravity on it, M33 constant
    assert M[0, 1] == 0 and M[0, 2] == 0 and G[0] == 0
    assert M[2, 2].is_number and C[2, 2] == 0
    assert M[0, 0].free_symbols == {q[1], q[2]} and M[1, 1].free_symbols == {q[2]}


def test_seed_gravity_is_the_gradient_of_the_potential_from_symbolic_kinematics(seed_sd):
    """G = ∂V/∂q with V from hydroarm.kinematics.symbolic's link transforms (independent of
    the derivation's own kinematics)."""
    sd = seed_sd[0]
    qs, Ts, _ = link_transforms_symbolic(SEED, q=sd.q)
    g = sp.Matrix([0, 0, sp.Rational("-9.81")])
    P = SEED.packed
    V = sp.Integer(0)
    for i, T in enumerate(Ts):
        c = sp.Matrix([exact_number(x) for x in P.com[i]])
        V -= exact_number(P.mass[i]) * (g.T @ (T[:3, :3] @ c + T[:3, 3]))[0, 0]
    for j in range(3):
        assert sp.simplify(sp.diff(V, qs[j]) - sd.G[j]) == 0


def test_seed_christoffel_symbols_are_the_papers_corrected_dijk(seed_sd):
    sd = seed_sd[0]
    Gam = sd.christoffel()
    f = sp.lambdify([sd.q], Gam, modules="numpy")
    for q, _, _ in _states(3, 3, k=3):
        assert_close(np.array(f(q), dtype=float), lagrange_terms(SEED, q).Dijk, "D_ijk")


def test_gravity_option_and_base_transform():
    """Gravity in the mounting frame, any direction; a random base pose and skew axes."""
    arm = random_model(2, 4, prismatic=0.5)
    gvec = (1.5, -2.0, -9.0)
    f = derive_dynamics(arm, gravity=gvec).numeric()
    for q, qd, qdd in _states(2, 4, k=3):
        ref = inverse_dynamics_lagrange(arm, q, qd, qdd, gravity=gvec)
        ref = ref + arm.packed.armature * qdd
        assert_close(f.tau(q, qd, qdd), ref, "tau, gravity option")
    with pytest.raises(InputError, match="gravity"):
        derive_dynamics(arm, gravity=(0.0, 9.81))


# --- prismatic joints, friction, payload -----------------------------------------------------


def test_prismatic_arm_agrees_with_rnea(prismatic_arm):
    arm, sd = prismatic_arm
    assert "prismatic" in sd.joint_types and sd.friction
    f = sd.numeric()
    n = arm.dof
    for q, qd, qdd in _states(n, 5):
        assert_close(f.M(q), hydroarm.mass_matrix(arm, q), "M")
        C = hydroarm.coriolis_matrix(arm, q, qd)
        assert_close(f.C(q, qd), C, "C")
        assert_close(f.C(q, qd) @ qd, C @ qd, "C qd")
        assert_close(f.G(q), hydroarm.gravity_torque(arm, q), "G")
        # friction=True: τ includes b q̇ + F_c tanh(q̇/ε)
        assert_close(f.tau(q, qd, qdd), hydroarm.inverse_dynamics(arm, q, qd, qdd), "tau")
    assert sp.simplify(sd.M - sd.M.T) == sp.zeros(n, n)


def test_prismatic_arm_without_friction():
    arm = random_model(**PRISMATIC_ARMS["origin-prismatic+mdh-2"])
    sd = derive_dynamics(arm)
    assert not sd.tau.has(sp.tanh)
    f = sd.numeric()
    for q, qd, qdd in _states(2, 6, k=3):
        ref = hydroarm.inverse_dynamics(arm, q, qd, qdd, friction=False)
        assert_close(f.tau(q, qd, qdd), ref, "tau")
    assert sd.joint_types[0] == "prismatic"
    # a first prismatic joint carries the whole arm: M11 = total mass + armature, constant,
    # and nothing depends on q1 or its rate
    assert sd.M[0, 0].is_number
    assert float(sd.M[0, 0]) == pytest.approx(arm.total_mass + arm.joints[0].armature, 1e-14)
    assert not (sd.tau.free_symbols & {sd.q[0], sd.qd[0]})
    tex = sd.latex()
    assert r"\ddot{q}_{1}" in tex and r"\ddot{\theta}_{2}" in tex and r"\theta_{1}" not in tex


def test_no_simplify_gives_the_same_numbers(seed_num):
    sd = derive_dynamics(SEED, simplify=False)
    assert not sd.simplified
    f = sd.numeric()
    for q, qd, qdd in _states(3, 7, k=3):
        assert_close(f.tau(q, qd, qdd), seed_num.tau(q, qd, qdd), "tau, no simplify")
        assert_close(f.C(q, qd), seed_num.C(q, qd), "C, no simplify")


def test_symbolic_parameters_of_the_seed_arm(seed_sd):
    sd = derive_dynamics(SEED, symbolic_parameters=True, friction=True)
    names = {str(s): v for s, v in sd.parameters.items()}
    assert names["m_3"] == 1.4 and names["a_2"] == 0.4 and names["d_1"] == 0.1
    assert names["g"] == 9.81 and names["c_x2"] == -0.2 and names["I_zz3"] == 0.01460667
    assert "a_1" not in names and "c_y2" not in names  # zeros stay 0
    m3, a3, cx3, Izz3 = (
        sp.Symbol(s, **kw)
        for s, kw in [
            ("m_3", {"positive": True}),
            ("a_3", {"real": True}),
            ("c_x3", {"real": True}),
            ("I_zz3", {"real": True}),
        ]
    )
    assert sp.expand(sd.M[2, 2] - (Izz3 + m3 * (a3 + cx3) ** 2)) == 0
    # the model's exact values give back the numeric derivation
    exact = {s: sp.Rational(repr(v)) for s, v in sd.parameters.items()}
    num = seed_sd[0]
    for a, b in [(sd.M, num.M), (sd.G, num.G)]:
        assert sp.simplify(a.xreplace(exact) - b) == sp.zeros(*b.shape)
    f = sd.numeric()
    for q, qd, qdd in _states(3, 8, k=3):
        assert_close(f.tau(q, qd, qdd), hydroarm.inverse_dynamics(SEED, q, qd, qdd), "tau")
        assert_close(f.M(q), hydroarm.mass_matrix(SEED, q), "M")


def test_numeric_functions_reject_bad_states(seed_num):
    with pytest.raises(InputError, match="q must be 3 finite numbers"):
        seed_num.M([0.0, 1.0])
    with pytest.raises(InputError, match="qd"):
        seed_num.C(np.zeros(3), [0.0, np.nan, 0.0])


def test_exact_numbers():
    assert exact_number(0.35) == sp.Rational(7, 20)
    assert exact_number(6.123233995736766e-17) == 0
    assert exact_number(0.7071067811865476) == sp.sqrt(2) / 2
    assert exact_number(1 / 3) == sp.Rational(1, 3)
    assert exact_number(0.00291667) == sp.Rational(291667, 10**8)
    x = 0.123456789012345
    assert float(exact_number(x)) == x
    with pytest.raises(InputError):
        exact_number(float("nan"))


# --- LaTeX and text --------------------------------------------------------------------------


def test_latex_output(seed_sd):
    sd = seed_sd[0]
    tex = sd.latex()
    assert tex.count(r"\begin{align*}") == 4 and tex.count(r"\end{align*}") == 4
    for needle in [
        r"\theta_{2}",
        r"\dot{\theta}_{1}",
        r"\ddot{\theta}_{3}",
        "M_{11} &=",
        r"\tau_{3} &=",
    ]:
        assert needle in tex, needle
    assert r"\cos{\left(2 \theta_{2} \right)}" in tex
    assert "M_{21}" not in tex  # symmetric: the upper triangle
    assert "0.159724" in tex and r"\frac" not in tex
    exact = sd.latex(digits=None)
    assert r"\frac{255559 \cos{\left(2 \theta_{2} \right)}}{1600000}" in exact
    # the text listing parses back into the same expressions
    for line in sd.text(digits=None).splitlines()[1:]:
        name, expr = line.split(" = ")
        if name == "G2":
            assert sp.sympify(expr, locals={str(s): s for s in sd.q}) == sd.G[1]


# --- command line ----------------------------------------------------------------------------


def run(*args: str):
    return CliRunner().invoke(cli, list(args), env={"COLUMNS": "200"}, catch_exceptions=False)


@pytest.fixture
def reuse_seed(monkeypatch, seed_sd):
    """derive_dynamics for the CLI: the module's seed derivation for the seed arm with the
    default options (saves a derivation per call), the real function otherwise."""
    import hydroarm.dynamics.symbolic as symbolic

    real = symbolic.derive_dynamics
    calls = []

    def derive(model, **kw):
        calls.append((model.name, kw))
        default = dict(simplify=True, friction=False, symbolic_parameters=False)
        if model.name == "seed" and kw == default:
            return seed_sd[0]
        return real(model, **kw)

    monkeypatch.setattr(symbolic, "derive_dynamics", derive)
    return calls


def test_cli_latex_to_stdout_and_file(tmp_path, reuse_seed):
    r = run("derive", "seed", "--latex")
    assert r.exit_code == 0, r.output
    assert r"\begin{align*}" in r.stdout and r"\dot{\theta}_{1}" in r.stdout
    assert r"\theta_{2}" in r.stdout  # (nothing depends on the yaw angle θ1 itself)
    out = tmp_path / "seed.tex"
    r = run("derive", "--latex", "--out", str(out))  # MODEL defaults to seed
    assert r.exit_code == 0, r.output
    assert r.stdout == ""
    assert "wrote" in r.stderr and str(out) in r.stderr
    assert out.read_text().startswith("% hydroarm: closed-form dynamics of model 'seed'")
    assert r"\tau_{3}" in out.read_text()
    assert not list(tmp_path.glob(".*tmp"))  # atomic write left no temporary file
    assert [name for name, _ in reuse_seed] == ["seed", "seed"]


def test_cli_json(seed_sd):
    r = run("derive", "seed", "--json")
    assert r.exit_code == 0, r.output
    doc = json.loads(r.stdout)
    assert doc["model"] == "seed" and doc["dof"] == 3
    assert isinstance(doc["seconds"], float) and 0 < doc["seconds"] < 60
    assert len(doc["M"]) == 3 and all(len(row) == 3 for row in doc["M"] + doc["C"])
    assert len(doc["G"]) == 3 and len(doc["tau"]) == 3
    sd = seed_sd[0]
    syms = {str(s): s for s in sd.q + sd.qd + sd.qdd}
    for j in range(3):
        assert sp.sympify(doc["tau"][j], locals=syms) - sd.tau[j] == 0
        for k in range(3):
            assert sp.sympify(doc["M"][j][k], locals=syms) - sd.M[j, k] == 0
            assert sp.sympify(doc["C"][j][k], locals=syms) - sd.C[j, k] == 0


def test_cli_text_no_simplify_and_help():
    r = run("derive", "seed", "--no-simplify", "--digits", "4")
    assert r.exit_code == 0, r.output
    lines = r.stdout.splitlines()
    assert lines[0].startswith("# seed: 3 DOF")
    assert [ln.split(" = ")[0] for ln in lines[1:]][:6] == [
        "M11",
        "M12",
        "M13",
        "M22",
        "M23",
        "M33",
    ]
    assert any(ln.startswith("tau3 = ") for ln in lines)
    r = run("derive", "--help")
    assert r.exit_code == 0
    for opt in ("--latex", "--out", "--json", "--no-simplify", "[MODEL]"):
        assert opt in r.stdout


def test_cli_bad_model_is_one_line_error(capfd):
    code = cli.main(["derive", "no-such-arm"], standalone_mode=False)
    err = capfd.readouterr().err
    assert code == 1
    assert err.startswith("hydroarm: error: no-such-arm") and err.count("\n") == 1
    code = cli.main(["derive", "seed", "--json", "--latex"], standalone_mode=False)
    err = capfd.readouterr().err
    assert code == 2 and err.count("\n") == 1 and "exclude each other" in err


def test_import_hydroarm_and_cli_do_not_load_sympy():
    code = "import sys, hydroarm, hydroarm.cli; print('sympy' in sys.modules)"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "False"


# --- the documentation -----------------------------------------------------------------------


def test_doc_worked_example_matches_the_code(seed_sd, seed_num):
    sd = seed_sd[0]
    text = DOC.read_text()
    block = re.search(r"```text\n(G1 = .*?)```", text, re.S).group(1)
    local = {str(s): s for s in sd.q}
    found = {}
    for line in block.strip().splitlines():
        name, expr = (s.strip() for s in line.split("="))
        found[name] = parse_expr(
            expr, local_dict=local, transformations=standard_transformations + (rationalize,)
        )
    assert set(found) == {"G1", "G2", "G3", "M11", "M12", "M13", "M22", "M23", "M33"}
    for name, e in found.items():
        code = (
            sd.G[int(name[1]) - 1] if name[0] == "G" else sd.M[int(name[1]) - 1, int(name[2]) - 1]
        )
        assert sp.expand(e - code) == 0, name  # exactly the code's expression
    # the quoted numbers at q = (0, π/6, −π/3)
    assert "G = (0, 10.194851, 2.3787986) N·m" in text
    assert "M₁₁ = 0.46430157" in text and "M₂₂ = 0.50315792" in text and "0.12660667" in text
    q = np.array([0.0, np.pi / 6, -np.pi / 3])
    np.testing.assert_allclose(seed_num.G(q), [0.0, 10.194851, 2.3787986], rtol=0, atol=5e-7)
    np.testing.assert_allclose(hydroarm.gravity_torque(SEED, q), seed_num.G(q), atol=1e-12)
    M = seed_num.M(q)
    np.testing.assert_allclose(
        [M[0, 0], M[1, 1], M[1, 2]], [0.46430157, 0.50315792, 0.12660667], rtol=0, atol=5e-9
    )


def test_doc_python_example_runs(capsys):
    text = DOC.read_text()
    block = re.search(r"## From Python\n\n```python\n(.*?)```", text, re.S).group(1)
    namespace: dict = {}
    exec(compile(block, str(DOC), "exec"), namespace)  # our own documentation
    out = capsys.readouterr().out.splitlines()
    assert out[1] == "22563*cos(q2)/2500 + 6867*cos(q2 + q3)/2500"
    ref = hydroarm.inverse_dynamics(
        SEED, namespace["q"], namespace["qd"], namespace["qdd"], friction=False
    )
    assert_close(namespace["tau"], ref, "doc tau")
