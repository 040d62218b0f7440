"""The paper's Table I (Section III), exact; its two errata; Figs 4-6; ``hydroarm trajectory``."""

from __future__ import annotations

import json
import re
import subprocess
import sys
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np
import pytest
import sympy as sp
from click.testing import CliRunner

from hydroarm.cli import cli
from hydroarm.trajectory.paper import (
    errata,
    format_poly,
    paper_table,
    paper_trajectory,
    printed_table,
)

ROOT = Path(__file__).resolve().parents[1]
pi = sp.pi
t = sp.Symbol("t", real=True, nonnegative=True)
R = sp.Rational

# Table I, hand-derived from eq. (5) with θ0 = (0, -π/2, 0), t_f = 10 s
ROW1 = (R(1, 100) * pi * t**2 - R(1, 1500) * pi * t**3, pi / 50 * t - pi / 500 * t**2)
ROW1 += (pi / 50 - pi / 250 * t,)
ROW2 = (
    -pi / 2 + R(3, 100) * pi * t**2 - pi / 500 * t**3,
    R(3, 50) * pi * t - R(3, 500) * pi * t**2,
)
ROW2 += (R(3, 50) * pi - R(3, 250) * pi * t,)
ROW3_PLUS = (pi / 200 * t**2 - pi / 3000 * t**3, pi / 100 * t - pi / 1000 * t**2)
ROW3_PLUS += (pi / 100 - pi / 500 * t,)
QUANT = ("theta", "theta_d", "theta_dd")


def entries(table):
    return [tuple(r.entry(k) for k in QUANT) for r in table.rows]


def same(a, b) -> bool:
    return sp.expand(a - b) == 0


@pytest.mark.parametrize("variant", ["text", "table"])
def test_rows_exact(variant):
    tab = paper_table(variant)
    row3 = ROW3_PLUS if variant == "table" else tuple(-e for e in ROW3_PLUS)
    for got, want in zip(entries(tab), (ROW1, ROW2, row3), strict=True):
        for g, w in zip(got, want, strict=True):
            assert same(g, w), (variant, g, w)
    assert tab.theta3f_sign == (1 if variant == "table" else -1)
    assert same(tab.thetaf[2], (1 if variant == "table" else -1) * pi / 6)
    # every coefficient a rational multiple of π (exact, no floats)
    for r in tab.rows:
        for c in r.coefficients:
            assert (c / pi).is_Rational


def test_default_is_the_text():
    assert [r.theta for r in paper_table().rows] == [r.theta for r in paper_table(-1).rows]
    assert same(paper_table().rows[2].theta, -pi / 200 * t**2 + pi / 3000 * t**3)


def test_printed_table_rows_1_2_match_except_row2_acceleration():
    printed = printed_table()
    for got, want in zip(printed[0], ROW1, strict=True):
        assert same(got, want)
    assert same(printed[1][0], ROW2[0]) and same(printed[1][1], ROW2[1])
    assert same(printed[1][2], R(3, 50) * pi - R(3, 2500) * pi * t)  # the misprint
    assert not same(printed[1][2], ROW2[2])
    # the printed θ̈2 is not even the derivative of the printed θ̇2
    assert not same(sp.diff(printed[1][1], t), printed[1][2])
    for got, want in zip(printed[2], ROW3_PLUS, strict=True):
        assert same(got, want)


def test_errata_detected_exactly_text_variant():
    diffs = paper_table("text").differences
    assert [(d.joint, d.quantity) for d in diffs] == [
        (2, "theta_dd"),
        (3, "theta"),
        (3, "theta_d"),
        (3, "theta_dd"),
    ]
    d2 = diffs[0]
    assert d2.terms == ((1, -R(3, 2500) * pi, -R(3, 250) * pi),)  # only the t term
    assert not d2.sign_flipped
    for d in diffs[1:]:
        assert d.sign_flipped
        assert all(same(p, -c) and p != 0 for _, p, c in d.terms)
    # row 3 θ: the t² and t³ terms differ, the constant (0) does not
    assert [k for k, _, _ in diffs[1].terms] == [2, 3]


def test_errata_detected_exactly_table_variant():
    diffs = paper_table("table").differences
    assert [(d.joint, d.quantity) for d in diffs] == [(2, "theta_dd")]
    assert diffs[0].describe() == "row 2 θ̈: printed 3π/50 - 3π/2500·t, exact 3π/50 - 3π/250·t"


def test_errata_list():
    es = errata()
    assert [e.key for e in es] == ["table1-row2-acceleration", "table1-row3-sign"]
    assert es[0].printed == "3π/50 - 3π/2500·t" and es[0].correct == "3π/50 - 3π/250·t"
    assert "π/200·t² - π/3000·t³" in es[1].printed and "+π/6" in es[1].printed
    assert es[1].correct.startswith("-π/200·t² + π/3000·t³") and "-π/6" in es[1].correct
    assert all(e.hydroarm for e in es)


def test_pretty_ascii_latex_forms():
    tab = paper_table("table")
    assert tab.pretty() == [
        ["π/100·t² - π/1500·t³", "π/50·t - π/500·t²", "π/50 - π/250·t"],
        ["-π/2 + 3π/100·t² - π/500·t³", "3π/50·t - 3π/500·t²", "3π/50 - 3π/250·t"],
        ["π/200·t² - π/3000·t³", "π/100·t - π/1000·t²", "π/100 - π/500·t"],
    ]
    assert (
        tab.rows[1].latex("theta")
        == r"-\frac{\pi}{2} + \frac{3\pi}{100} t^{2} - \frac{\pi}{500} t^{3}"
    )
    assert r"\begin{tabular}" in tab.latex() and r"\ddot{\theta}" in tab.latex()
    # the ascii form parses back to the same expression
    for r in paper_table("text").rows:
        for k in QUANT:
            back = sp.sympify(format_poly(r.entry(k), "ascii"), locals={"t": t})
            assert same(back, r.entry(k))
    assert format_poly(sp.Integer(0)) == "0"


@pytest.mark.parametrize("variant", ["text", "table"])
def test_numeric_equals_exact(variant):
    traj = paper_trajectory(variant)
    exact = np.array([[float(c) for c in r.coefficients] for r in paper_table(variant).rows])
    assert traj.coefficients.shape == (3, 4)
    np.testing.assert_allclose(traj.coefficients, exact, rtol=0, atol=1e-15)
    ts = np.linspace(0, 10, 41)
    q, qd, qdd = traj.sample(ts)
    for j, r in enumerate(paper_table(variant).rows):
        for arr, e in ((q, r.theta), (qd, r.theta_d), (qdd, r.theta_dd)):
            f = sp.lambdify(t, e, "numpy")
            np.testing.assert_allclose(arr[:, j], np.broadcast_to(f(ts), ts.shape), atol=1e-13)


def test_worked_example_of_the_docs():
    """docs/paper-table-1.md: θ2(5) = 0 exactly, θ̇2 peaks at 3π/20 rad/s at t = 5 s,
    θ̈2(0) = 3π/50 rad/s², θ3(10) = -π/6 (text)."""
    row2 = paper_table().rows[1]
    assert row2.theta.subs(t, 5) == 0
    assert sp.solve(sp.diff(row2.theta_d, t), t) == [5]
    assert row2.theta_d.subs(t, 5) == R(3, 20) * pi
    assert row2.theta_dd.subs(t, 0) == R(3, 50) * pi
    assert paper_table().rows[2].theta.subs(t, 10) == -pi / 6
    assert paper_table("table").rows[2].theta.subs(t, 10) == pi / 6
    printed_dd2 = printed_table()[1][2]
    assert printed_dd2.subs(t, 10) == R(6, 125) * pi  # the misprint would not stop the joint
    doc = (ROOT / "docs" / "paper-table-1.md").read_text(encoding="utf-8")
    for s in ("3π/20", "θ2(5) = 0", "3π/50 - 3π/250·t", "3π/2500", "6π/125"):
        assert s in doc
    # the doc's tables are the pretty rows of both variants
    for variant in ("text", "table"):
        for j, row in enumerate(paper_table(variant).pretty(), start=1):
            assert f"| {j} | " + " | ".join(row) + " |" in doc
    readme = (ROOT / "README.md").read_text(encoding="utf-8")
    assert "## The paper's Table I" in readme and "hydroarm trajectory --paper" in readme
    for row in paper_table().pretty():
        for cell in row:
            assert cell in readme


def test_docs_python_example_prints_what_it_says(capsys):
    doc = (ROOT / "docs" / "paper-table-1.md").read_text(encoding="utf-8")
    (code,) = re.findall(r"```python\n(.*?)```", doc, flags=re.S)
    exec(compile(code, "paper-table-1.md", "exec"), {})
    want = [ln.split("# ")[-1].strip() for ln in code.splitlines() if "print(" in ln]
    assert capsys.readouterr().out.splitlines() == want


# ---- the command line -----------------------------------------------------------------------


def run(*args: str):
    return CliRunner().invoke(cli, list(args), env={"COLUMNS": "200"}, catch_exceptions=False)


PNG_MAGIC = b"\x89PNG\r\n\x1a\n"


def test_cli_paper_writes_png_and_svg(tmp_path):
    out = tmp_path / "figs"
    r = run("trajectory", "--paper", "--out", str(out), "--svg")
    assert r.exit_code == 0, r.output
    from matplotlib.image import imread

    pngs = sorted(out.glob("*.png"))
    svgs = sorted(out.glob("*.svg"))
    assert [p.stem for p in pngs] == [
        "fig4_joint_displacement",
        "fig5_joint_velocity",
        "fig6_joint_acceleration",
    ]
    assert [p.stem for p in svgs] == [p.stem for p in pngs]
    for p in pngs:
        assert p.read_bytes()[:8] == PNG_MAGIC
        img = imread(p)
        assert img.shape[0] == 675 and img.shape[1] == 1050 and img.shape[2] in (3, 4)  # 7×4.5 in
        assert img[..., :3].std() > 0.05  # not blank
    for p in svgs:
        root = ET.fromstring(p.read_bytes())
        assert root.tag.endswith("svg")
        assert len(list(root.iter())) > 50
    assert not list(out.glob(".*tmp"))  # atomic writes leave no temporary files
    for p in [*pngs, *svgs]:
        assert f"wrote {p}" in r.stdout
    # the rows and the errata on stdout
    assert "π/100·t² - π/1500·t³" in r.stdout
    assert "-π/200·t² + π/3000·t³" in r.stdout and "π/200·t² - π/3000·t³" in r.stdout
    assert "3π/2500" in r.stdout and "Errata:" in r.stdout
    # the README quotes the text variant's rows as the command prints them
    readme = (ROOT / "README.md").read_text(encoding="utf-8")
    section = readme.split("## The paper's Table I", 1)[1].split("\n## ", 1)[0]
    block = re.search(r"```\n(  joint .*?)```", section, flags=re.S)[1].splitlines()
    out_lines = r.stdout.splitlines()
    start = out_lines.index(block[0])
    assert len(block) == 4 and out_lines[start : start + 4] == block


def test_cli_paper_json(tmp_path):
    r = run("trajectory", "--paper", "--json", "--out", str(tmp_path))
    assert r.exit_code == 0, r.output
    doc = json.loads(r.stdout)
    assert set(doc["variants"]) == {"text", "table"}
    text_rows = doc["variants"]["text"]["rows"]
    assert text_rows[0]["theta"]["ascii"] == "pi/100*t**2 - pi/1500*t**3"
    assert text_rows[0]["theta"]["pretty"] == "π/100·t² - π/1500·t³"
    assert text_rows[1]["theta_dd"]["coefficients"] == ["3*pi/50", "-3*pi/250"]
    assert text_rows[2]["coefficients"] == ["0", "0", "-pi/200", "pi/3000"]
    assert text_rows[2]["coefficients_float"][2] == pytest.approx(-np.pi / 200, abs=1e-16)
    assert doc["variants"]["table"]["rows"][2]["coefficients"] == ["0", "0", "pi/200", "-pi/3000"]
    assert doc["variants"]["text"]["theta3f"] == "-pi/6"
    assert [e["key"] for e in doc["errata"]] == ["table1-row2-acceleration", "table1-row3-sign"]
    assert len(doc["variants"]["text"]["differs_from_printed"]) == 4
    assert len(doc["variants"]["table"]["differs_from_printed"]) == 1
    assert len(doc["figures"]) == 3 and all(Path(p).exists() for p in doc["figures"])


def test_cli_paper_rejects_model_arguments():
    r = run("trajectory", "seed", "--paper")
    assert r.exit_code == 2
    assert r.stderr.startswith("hydroarm: error: --paper takes no MODEL")


def test_cli_general_bad_q0_length_one_line(tmp_path):
    r = run("trajectory", "seed", "--q0", "0,-1.5708", "--qf", "1,1,0", "--tf", "2")
    assert r.exit_code == 1
    (line,) = r.stderr.splitlines()
    assert line == "hydroarm: error: --q0 has 2 values but model 'seed' has 3 joints"
    assert r.stdout == ""


def test_cli_general_limits_and_parsing(tmp_path):
    r = run("trajectory", "seed", "--q0", "0 -170 0", "--qf", "0,0,0", "--tf", "2", "--deg")
    assert r.exit_code == 1
    (line,) = r.stderr.splitlines()
    assert "joint2 = -170 deg is outside its limits [-135, 135] deg" in line
    r = run("trajectory", "seed", "--q0", "0,__import__,0", "--qf", "0,0,0", "--tf", "2")
    assert r.exit_code == 2 and len(r.stderr.splitlines()) == 1
    assert "is not a number" in r.stderr
    r = run("trajectory", "seed", "--q0", "0,0,0", "--qf", "0,0,0", "--tf", "0")
    assert r.exit_code == 1 and r.stderr.strip() == "hydroarm: error: --tf must be > 0 s, got 0.0"


def test_cli_general_seed(tmp_path):
    args = ["trajectory", "seed", "--q0", "0,-pi/2,0", "--qf", "pi/3 pi/2 -pi/6", "--tf", "10"]
    r = run(*args, "--out", str(tmp_path), "--json", "--csv", "--samples", "11")
    assert r.exit_code == 0, r.output
    doc = json.loads(r.stdout)
    np.testing.assert_allclose(doc["coefficients"], paper_trajectory().coefficients, atol=1e-15)
    v2 = doc["peaks"][1]
    assert v2["velocity_max"] == pytest.approx(3 * np.pi / 20, abs=1e-14)
    assert v2["t_velocity_max_s"] == pytest.approx(5.0, abs=1e-9)
    assert v2["acceleration_max"] == pytest.approx(3 * np.pi / 50, abs=1e-14)
    assert v2["velocity_limit"] == 2.0 and v2["within_velocity_limit"]
    assert doc["warnings"] == [] and len(doc["figures"]) == 3
    lines = Path(doc["csv"]).read_text().splitlines()
    assert len(lines) == 12 and lines[0].startswith("t_s,q_joint1,q_joint2,q_joint3,qd_joint1")
    last = [float(x) for x in lines[-1].split(",")]
    assert last[0] == 10.0 and last[3] == pytest.approx(-np.pi / 6, abs=1e-15)
    # too fast: a warning on stderr, still exit 0
    r = run(*args[:-1], "2", "--out", str(tmp_path))
    assert r.exit_code == 0
    assert r.stderr.strip() == (
        "hydroarm: warning: joint2 peaks at 2.35619 rad/s, above its velocity limit 2"
    )
    assert re.search(r"joint2\s+2\.35619\s+1\s+2\s+OVER", r.stdout)


def test_import_hydroarm_stays_light():
    code = (
        "import sys, hydroarm, hydroarm.cli, hydroarm.trajectory.paper, hydroarm.viz; "
        "print(sorted({'sympy', 'matplotlib'} & {m.split('.')[0] for m in sys.modules}))"
    )
    out = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, check=True
    ).stdout
    assert out.strip() == "[]"
