"""``hydroarm reproduce-paper`` end to end on a shortened horizon, and ``hydroarm report``: the
page embeds every figure as a decodable PNG, and every number in its tables is the saved
results' (or the model's)."""

from __future__ import annotations

import base64
import csv
import html
import io
import json
import re
import tomllib
from html.parser import HTMLParser
from pathlib import Path

import numpy as np
import pytest
from click.testing import CliRunner

from hydroarm.cli import cli
from hydroarm.cli.paper_cmd import PAPER_RUNS

PNG = b"\x89PNG\r\n\x1a\n"


def run(*args: str):
    return CliRunner().invoke(cli, list(args), env={"COLUMNS": "200"}, catch_exceptions=False)


class Page(HTMLParser):
    """The parts of the report the tests look at: images, figure ids, numeric cells, tables."""

    def __init__(self, text: str):
        super().__init__(convert_charrefs=True)
        self.images: list[dict[str, str]] = []
        self.figures: list[str] = []
        self.cells: list[dict[str, str]] = []
        self.tables: list[str] = []
        self._cell: dict[str, str] | None = None
        self.feed(text)

    def handle_starttag(self, tag, attrs):
        a = {k: v or "" for k, v in attrs}
        if tag == "img":
            self.images.append(a)
        elif tag == "figure":
            self.figures.append(a.get("id", ""))
        elif tag == "table":
            self.tables.append(a.get("class", ""))
        elif tag == "td" and "data-value" in a:
            self._cell = {**a, "text": ""}

    def handle_data(self, data):
        if self._cell is not None:
            self._cell["text"] += data

    def handle_endtag(self, tag):
        if tag == "td" and self._cell is not None:
            self.cells.append(self._cell)
            self._cell = None


@pytest.fixture(scope="module")
def paper(tmp_path_factory):
    out = tmp_path_factory.mktemp("paper") / "out"
    r = run("reproduce-paper", "--out", str(out), "--short", "--json")
    assert r.exit_code == 0, r.output
    return out, json.loads(r.stdout)


def _column(path: Path, column: str) -> np.ndarray:
    with open(path, encoding="utf-8", newline="") as f:
        rows = list(csv.reader(f))
    k = rows[0].index(column)
    return np.array([float(row[k]) for row in rows[1:]])


def _stat(base: Path, source: str, column: str, stat: str, row: str = "") -> float:
    if stat in ("difference", "ratio"):
        a, b = (_stat(base, s, column, "max_abs") for s in source.split("|"))
        return b - a if stat == "difference" else b / a
    if source.endswith(".json"):  # a saved summary: the value at the dotted key
        assert stat == "value"
        return _dotted(json.loads((base / source).read_text(encoding="utf-8")), column)
    if source.endswith("result.npz"):  # the saved meta, at a dotted key
        assert stat == "value" and column.startswith("meta.")
        with np.load(base / source) as d:
            return _dotted(json.loads(str(d["meta_json"])), column.removeprefix("meta."))
    x = _column(base / source, column)
    return {"max_abs": lambda: float(np.abs(x).max()), "last": lambda: float(x[-1]),
            "first": lambda: float(x[0]), "change": lambda: float(x[-1] - x[0]),
            "row": lambda: float(x[int(row)]), "count": lambda: float(x.size)}[stat]()  # fmt: skip


def _dotted(node, key: str) -> float:
    for part in key.split("."):
        node = node[int(part)] if isinstance(node, list) else node[part]
    return float(node)


def _model_value(ref: str, key: str) -> float:
    from hydroarm import load_model
    from hydroarm.cli.model_cmd import model_summary

    return _dotted(model_summary(load_model(ref)), key)


def check_page(base: Path, text: str, figures_dir: Path | None = None) -> Page:
    """Every image a PNG data URI (and the file of its figure, if ``figures_dir``); every
    numeric cell equal to its source; returns the parsed page."""
    from PIL import Image

    page = Page(text)
    assert page.images and len(page.images) == len(page.figures)
    for img, stem in zip(page.images, page.figures, strict=True):
        head, _, data = img["src"].partition(",")
        assert head == "data:image/png;base64"
        raw = base64.b64decode(data, validate=True)
        assert raw[:8] == PNG
        with Image.open(io.BytesIO(raw)) as im:
            im.verify()
        if figures_dir is not None:
            assert raw == (figures_dir / f"{stem}.png").read_bytes(), stem
    if figures_dir is not None:
        assert sorted(page.figures) == sorted(p.stem for p in figures_dir.glob("*.png"))
    assert page.cells
    for c in page.cells:
        value, source, column, stat = (
            c[k] for k in ("data-value", "data-source", "data-column", "data-stat")
        )
        value = float(value)
        if source.startswith("model:"):
            assert stat == "value"
            assert value == _model_value(source.removeprefix("model:"), column), (source, column)
        else:
            assert value == _stat(base, source, column, stat, c.get("data-row", "")), (
                source,
                column,
                stat,
            )
        shown = float(c["text"])
        scale = float(c.get("data-scale", 1.0))
        assert shown == pytest.approx(value * scale, rel=1e-4, abs=1e-12), c
    return page


def test_every_run_is_written_with_its_files(paper):
    out, doc = paper
    assert list(doc["runs"]) == [key for key, _, _ in PAPER_RUNS]
    assert doc["duration_scale"] == 0.1
    for f in doc["files"]:
        assert Path(f).is_file(), f
    for key, s in doc["runs"].items():
        folder = out / key
        for name in ("result.npz", "summary.json", "joints.csv", "torques.csv", "com.csv"):
            assert (folder / name).is_file(), (key, name)
        assert (folder / "vehicle.csv").is_file() == (s["mode"] == "prescribed")
        full = {"trajectory": 10.0, "adams": 5.0, "seed": 12.0}[s["scenario"]]
        assert s["duration_s"] == pytest.approx(0.1 * full, abs=1e-12)
        t = _column(folder / "joints.csv", "t [s]")
        assert t[-1] == pytest.approx(0.1 * full, abs=1e-12)
        peak = [float(np.abs(_column(folder / "torques.csv", f"tau joint{j} [N·m]")).max())
                for j in (1, 2, 3)]  # fmt: skip
        assert s["peak_tau"] == peak
    assert doc["runs"]["adams-seawater"]["environment"] == "seawater 15 °C"
    assert doc["runs"]["adams-seawater"]["environment_detail"]["current_m_s"] == [0.0, 0.0, 0.0]
    assert doc["report"] == str(out / "report.html")


def test_the_report_embeds_every_figure_and_has_the_saved_numbers(paper):
    out, _ = paper
    text = (out / "report.html").read_text(encoding="utf-8")
    page = check_page(out, text, out / "figures")
    titles = " | ".join(img["alt"] for img in page.images)
    for n in range(4, 20):
        assert f"Fig. {n} (paper)" in titles, n
    assert "torque by effect" in titles
    tables = ("runs", "peaks", "limits", "effects", "wrenches", "model-joints", "model-links")
    for cls in (*tables, "errata"):
        assert cls in page.tables, cls
    # the peak table has every run's torques, with and without water
    sources = {c["data-source"] for c in page.cells if c["data-stat"] == "max_abs"}
    for key, _, _ in PAPER_RUNS:
        assert f"{key}/torques.csv" in sources, key
    diffs = [c for c in page.cells if c["data-stat"] == "difference"]
    assert len(diffs) == 3 * 3  # trajectory, adams, seed: dry and wet, 3 joints each
    assert "adams-vacuum/torques.csv|adams-seawater/torques.csv" in {
        c["data-source"] for c in diffs
    }
    # the errata and the scenario definitions
    assert "3π/50 - 3π/2500·t" in text and "3π/50 - 3π/250·t" in text
    assert "U_pjk" in text and "ρπr²L/4" in text
    pre = re.findall(r"<pre>(.*?)</pre>", text, re.S)
    scenarios = {sc["name"]: sc for sc in (tomllib.loads(html.unescape(t)) for t in pre)}
    adams = scenarios["adams"]
    assert adams["base"]["linear_acceleration"] == [0.3, 0.05, 0.0]
    assert adams["trajectory"]["qdd"] == [0.0, 0.08726646259971647, 0.17453292519943295]


def test_hydroarm_report_rebuilds_the_same_page(paper, tmp_path):
    out, _ = paper
    target = tmp_path / "again.html"
    r = run("report", str(out), "--out", str(target), "--json")
    assert r.exit_code == 0, r.output
    doc = json.loads(r.stdout)
    assert doc["report"] == str(target) and len(doc["runs"]) == len(PAPER_RUNS)
    assert target.read_bytes() == (out / "report.html").read_bytes()


def test_report_of_one_saved_run(paper, tmp_path):
    out, _ = paper
    folder = out / "seed"
    r = run("report", str(folder), "--out", str(tmp_path / "seed.html"))
    assert r.exit_code == 0, r.output
    assert "1 run(s)" in r.stdout
    page = check_page(folder, (tmp_path / "seed.html").read_text(encoding="utf-8"))
    assert {c["data-source"] for c in page.cells if c["data-stat"] == "max_abs"} >= {
        "torques.csv",
        "torque_effects.csv",
        "wrenches.csv",
    }


def test_text_from_the_files_is_escaped(paper, tmp_path):
    from hydroarm.sim.prescribed import run_prescribed
    from hydroarm.sim.scenario import load_scenario
    from hydroarm.viz.report import collect_runs, report_html

    nasty = '<script>alert("x")</script> & more'
    sc = load_scenario("adams", [f"description='{nasty}'", "duration=0.1"])
    run_prescribed(sc).save(tmp_path / "nasty")
    text = report_html(collect_runs(tmp_path / "nasty"), [], "a <title>")
    assert nasty not in text and "<script>" not in text
    assert html_escaped(nasty) in text and "<title>a &lt;title&gt;</title>" in text


def html_escaped(s: str) -> str:
    import html

    return html.escape(s, quote=True)


@pytest.mark.parametrize(
    ("args", "code", "needle"),
    [
        (("report", "no/such/folder"), 1, "no such folder"),
        (("reproduce-paper", "--out", "x", "--duration-scale", "0"), 2, "is not in (0, 10]"),
        (("reproduce-paper", "--out", "x", "--short", "--duration-scale", "2"), 2, "not both"),
        (("reproduce-paper",), 2, "Missing option '--out'"),
    ],
)
def test_bad_input_is_one_line(tmp_path, args, code, needle):
    r = CliRunner().invoke(cli, list(args), catch_exceptions=False)
    assert r.exit_code == code, r.output
    assert r.stderr.count("\n") == 1 and r.stderr.startswith("hydroarm: error: ")
    assert needle in r.stderr


def test_report_of_a_folder_without_results(tmp_path):
    (tmp_path / "empty").mkdir()
    r = CliRunner().invoke(cli, ["report", str(tmp_path / "empty")], catch_exceptions=False)
    assert r.exit_code == 1
    assert "no saved result (result.npz)" in r.stderr and r.stderr.count("\n") == 1
    (tmp_path / "bad").mkdir()
    (tmp_path / "bad" / "result.npz").write_bytes(b"not a zip file")
    r = CliRunner().invoke(cli, ["report", str(tmp_path / "bad")], catch_exceptions=False)
    assert r.exit_code == 1 and "cannot read the saved result" in r.stderr


def test_help():
    for cmd in ("reproduce-paper", "report"):
        r = run(cmd, "--help")
        assert r.exit_code == 0 and f"hydroarm {cmd}" in r.stdout and "--json" in r.stdout
