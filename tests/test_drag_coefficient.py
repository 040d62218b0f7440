"""C_d(Re) of a circular cylinder: White, Cheng, tables (DNV), κ(L/D), the compiled C_d·speed
for the strip-theory kernel and its NumPy twin, the Reynolds-range warning."""

from __future__ import annotations

import csv
import inspect
import math
import subprocess
import sys
import warnings
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import hydroarm.hydro
from hydroarm.hydro import drag_coefficient as dc
from hydroarm.hydro.drag_coefficient import (
    ReynoldsRangeWarning,
    cd_cheng,
    cd_speed_np,
    cd_table,
    cd_white,
    drag_coefficient,
    finite_length_factor,
    load_dnv_table,
    valid_reynolds_range,
    warn_reynolds,
)
from hydroarm.model.model import DRAG_KINDS
from hydroarm.validation import InputError

CSV = Path(hydroarm.hydro.__file__).parent / "data" / "cylinder_cd_dnv.csv"
EMPTY = np.zeros(0)


def read_csv_independently() -> tuple[np.ndarray, np.ndarray]:
    rows = [r for r in csv.reader(CSV.read_text().splitlines()) if r and not r[0].startswith("#")]
    assert rows[0] == ["reynolds", "cd"]
    data = np.array(rows[1:], dtype=float)
    return data[:, 0], data[:, 1]


def white_by_hand(re: float) -> float:
    return 1.18 + 6.8 * re**-0.89 + 1.96 / math.sqrt(re) - 0.0004 * re / (1 + 3.64e-7 * re**2)


def cheng_by_hand(re: float) -> float:
    return (
        11 * re**-0.75
        + 0.9 * (1 - math.exp(-1000 / re))
        + 1.2 * (1 - math.exp(-((re / 4500) ** 0.7)))
    )


# ------------------------------------------------------------------ correlations
@pytest.mark.parametrize(
    "re, expected",
    [
        # 1.18 + 6.8 + 1.96 - 0.0004/(1 + 3.64e-7)
        (1.0, 9.9396001),
        # 1.18 + 6.8·10^-2.67 + 1.96·10^-1.5 - 0.4/1.364 = 1.18 + 0.0145381 + 0.0619806 - 0.2932551
        (1e3, 0.9632636),
        # 1.18 + 6.8·10^-3.56 + 0.0196 - 4/37.4 = 1.18 + 0.0018729 + 0.0196 - 0.1069519
        (1e4, 1.0945210),
        # 1.18 + 6.8·10^-4.45 + 1.96·10^-2.5 - 40/3641 = 1.18 + 0.0002413 + 0.0061981 - 0.0109860
        (1e5, 1.1754533),
    ],
)
def test_white_against_hand_values(re, expected):
    assert cd_white(re) == pytest.approx(expected, rel=2e-7)
    assert cd_white(re) == pytest.approx(white_by_hand(re), rel=1e-13)


def test_white_published_sanity_values():
    assert cd_white(1.0) == pytest.approx(10.0, rel=0.01)  # C_d ≈ 10 at Re = 1
    # near Re = 1e4 the curve sits at 1.09 to 1.18 (measured data: about 1.1 to 1.2)
    assert 1.05 < cd_white(1e4) < 1.2
    assert 1.0 < cd_white(2e5) < 1.3


@pytest.mark.parametrize(
    "re, expected",
    [
        # 11 + 0.9 (1 - e^-1000) + 1.2 (1 - exp(-(1/4500)^0.7)) = 11 + 0.9 + 0.0033215
        (1.0, 11.9033215),
        # 11·1e-3 + 0.9 (1 - e^-0.1) + 1.2 (1 - exp(-(1e4/4500)^0.7))
        #   = 0.011 + 0.0856463 + 0.9912302
        (1e4, 1.0878765),
    ],
)
def test_cheng_against_hand_values(re, expected):
    assert cd_cheng(re) == pytest.approx(expected, rel=1e-6)


@pytest.mark.parametrize("re", [0.5, 3.0, 40.0, 1e3, 2.5e4, 1e5, 2e5])
def test_cheng_against_formula(re):
    assert cd_cheng(re) == pytest.approx(cheng_by_hand(re), rel=1e-13)


def test_correlations_vectorised_and_infinite_at_zero():
    re = np.array([0.0, 1.0, 1e4])
    w, c = cd_white(re), cd_cheng(re)
    assert w.shape == c.shape == (3,)
    assert np.isinf(w[0]) and np.isinf(c[0])
    assert w[2] == pytest.approx(white_by_hand(1e4), rel=1e-13)
    assert isinstance(cd_white(1e3), float)
    with pytest.raises(InputError, match=">= 0"):
        cd_white(-1.0)


# ------------------------------------------------------------------ tables
def test_dnv_table_loads_the_csv():
    re, cd = load_dnv_table()
    re_ref, cd_ref = read_csv_independently()
    assert np.array_equal(re, re_ref) and np.array_equal(cd, cd_ref)
    assert re.shape[0] == 22
    assert np.all(np.diff(re) > 0)
    assert cd.min() == 0.284 and re[np.argmin(cd)] == 6.38e5  # bottom of the drag crisis


def test_table_hits_csv_points_exactly():
    re, cd = read_csv_independently()
    assert np.array_equal(cd_table(re, re, cd), cd)
    for r, c in zip(re, cd, strict=True):
        assert cd_table(float(r), re, cd) == c
        assert drag_coefficient("table", r, table_re=re, table_cd=cd) == c


@given(k=st.integers(0, 20), w=st.floats(0.0, 1.0))
def test_table_is_linear_in_log_re(k, w):
    re, cd = read_csv_independently()
    r = re[k] ** (1 - w) * re[k + 1] ** w  # log10 r = (1-w) log10 re_k + w log10 re_k+1
    expected = cd[k] + w * (cd[k + 1] - cd[k])
    assert cd_table(r, re, cd) == pytest.approx(expected, rel=1e-9, abs=1e-12)


def test_table_midpoint_in_log_is_mean():
    re, cd = read_csv_independently()
    r = math.sqrt(2.72e5 * 2.97e5)
    assert cd_table(r, re, cd) == pytest.approx(0.5 * (1.169 + 1.112), rel=1e-12)


def test_table_held_constant_beyond_ends():
    re, cd = read_csv_independently()
    low = cd_table([0.0, 1e-3, 1.0, 1e3, 1.02e4], re, cd)
    high = cd_table([4.94e6, 5e6, 1e8, np.inf], re, cd)
    assert np.all(low == 1.208) and np.all(high == 0.678)


def test_table_validation():
    with pytest.raises(InputError, match="increasing"):
        cd_table(1e3, [1e3, 1e2], [1.0, 1.1])
    with pytest.raises(InputError, match="same length"):
        cd_table(1e3, [1e2, 1e3], [1.0])
    with pytest.raises(InputError, match="positive"):
        cd_table(1e3, [0.0, 1e3], [1.0, 1.0])


# ------------------------------------------------------------------ κ(L/D)
KAPPA_TABLE = [(2, 0.58), (5, 0.62), (10, 0.68), (20, 0.74), (40, 0.82), (50, 0.87), (100, 0.98)]


@pytest.mark.parametrize("ld, kappa", KAPPA_TABLE)
def test_kappa_at_table_points(ld, kappa):
    assert finite_length_factor(ld) == pytest.approx(kappa, abs=1e-15)


def test_kappa_between_and_beyond():
    # linear in log(L/D): the geometric mean of two rows gives the mean of their κ
    assert finite_length_factor(math.sqrt(2 * 5)) == pytest.approx(0.60, rel=1e-12)
    assert finite_length_factor(math.sqrt(50 * 100)) == pytest.approx(0.925, rel=1e-12)
    k = finite_length_factor(np.array([0.1, 1.0, 2.0, 100.0, 1e3, 1e6, np.inf]))
    assert np.allclose(k, [0.58, 0.58, 0.58, 0.98, 0.98, 0.98, 1.0], rtol=0, atol=1e-15)
    assert np.all(np.diff(finite_length_factor(np.geomspace(1, 200, 50))) >= 0)
    for bad in (0.0, -3.0, np.nan):
        with pytest.raises(InputError, match="L_over_D"):
            finite_length_factor(bad)


# ------------------------------------------------------------------ dispatcher and ranges
def test_dispatcher_by_name_and_index():
    re = np.array([10.0, 1e3, 1e5])
    assert np.array_equal(drag_coefficient("white", re), cd_white(re))
    assert np.array_equal(drag_coefficient(1, re), cd_cheng(re))
    assert np.array_equal(drag_coefficient("constant", re, cd=1.1), [1.1, 1.1, 1.1])
    t_re, t_cd = load_dnv_table()
    assert np.array_equal(
        drag_coefficient("table", re, table_re=t_re, table_cd=t_cd), cd_table(re, t_re, t_cd)
    )
    with pytest.raises(InputError, match="unknown drag kind 'stokes'"):
        drag_coefficient("stokes", re)
    with pytest.raises(InputError, match="cd"):
        drag_coefficient("constant", re)
    with pytest.raises(InputError, match="table_re"):
        drag_coefficient("table", re)


def test_valid_reynolds_range():
    assert valid_reynolds_range("white") == (0.0, 2e5)
    assert valid_reynolds_range("cheng") == (0.0, 2e5)
    assert valid_reynolds_range("constant") == (0.0, math.inf)
    assert valid_reynolds_range(3) == (0.0, math.inf)


# ------------------------------------------------------------------ C_d · speed
NUS = [1.1892e-6, 1.3604e-6, 1.1386e-6, 1.516e-5]


def reference_cd_speed(kind: str, s: float, D: float, nu: float, cd=1.05, tr=None, tc=None):
    re = s * D / nu
    if kind == "white":
        return white_by_hand(re) * s
    if kind == "cheng":
        return cheng_by_hand(re) * s
    if kind == "constant":
        return cd * s
    return float(cd_table(re, tr, tc)) * s


def flat_tables():
    """Two tables packed as PackedModel does: a dummy one first, then the DNV one at [t0, t1)."""
    re, cd = read_csv_independently()
    other_re, other_cd = np.array([1.0, 10.0, 100.0]), np.array([5.0, 3.0, 2.0])
    flat_re = np.ascontiguousarray(np.concatenate([other_re, re]))
    flat_cd = np.ascontiguousarray(np.concatenate([other_cd, cd]))
    return flat_re, flat_cd, 3, 3 + re.shape[0]


@settings(max_examples=300, deadline=None)
@given(
    kind=st.sampled_from(DRAG_KINDS),
    speed=st.floats(1e-6, 10.0),
    D=st.floats(0.01, 1.0),
    nu=st.sampled_from(NUS),
)
def test_cd_speed_is_cd_times_speed(kind, speed, D, nu):
    flat_re, flat_cd, t0, t1 = flat_tables()
    k = DRAG_KINDS.index(kind)
    got = dc.cd_speed(k, 1.05, flat_re, flat_cd, t0, t1, speed, D, nu)
    want = reference_cd_speed(kind, speed, D, nu, 1.05, flat_re[t0:t1], flat_cd[t0:t1])
    assert got == pytest.approx(want, rel=1e-12)
    kw = dict(cd=1.05, table_re=flat_re[t0:t1], table_cd=flat_cd[t0:t1])
    assert cd_speed_np(kind, speed, D, nu, **kw) == pytest.approx(got, rel=1e-12)
    assert dc.cd_speed(k, 1.05, flat_re, flat_cd, t0, t1, -speed, D, nu) == got  # |speed|


@pytest.mark.parametrize("kind", DRAG_KINDS)
def test_cd_speed_zero_at_rest_and_continuous(kind):
    flat_re, flat_cd, t0, t1 = flat_tables()
    k = DRAG_KINDS.index(kind)
    assert dc.cd_speed(k, 1.05, flat_re, flat_cd, t0, t1, 0.0, 0.1, 1.1892e-6) == 0.0
    assert cd_speed_np(kind, 0.0, 0.1, 1.1892e-6, 1.05, flat_re[t0:], flat_cd[t0:]) == 0.0
    speeds = 10.0 ** -np.arange(1.0, 301.0, 1.0)
    vals = np.array(
        [dc.cd_speed(k, 1.05, flat_re, flat_cd, t0, t1, s, 0.1, 1.1892e-6) for s in speeds]
    )
    assert np.all(np.isfinite(vals)) and np.all(vals > 0)
    assert np.all(np.diff(vals) < 0)  # decreasing towards rest
    assert vals[-1] < 1e-30
    # White near rest: the 6.8 (ν/D)^0.89 s^0.11 term dominates and vanishes like s^0.11
    if kind == "white":
        s = 1e-40
        lead = 6.8 * (1.1892e-6 / 0.1) ** 0.89 * s**0.11
        assert vals[39] == pytest.approx(lead, rel=1e-6)


def test_cd_speed_compiled_equals_numpy_on_a_grid():
    flat_re, flat_cd, t0, t1 = flat_tables()
    speeds = np.concatenate([[0.0, 1e-300, 1e-12], np.geomspace(1e-6, 50.0, 200)])
    for kind in DRAG_KINDS:
        k = DRAG_KINDS.index(kind)
        for D, nu in [(0.05, 1.1892e-6), (0.3, 1.516e-5), (1.0, 1.0e-6)]:
            comp = np.array(
                [dc.cd_speed(k, 0.9, flat_re, flat_cd, t0, t1, s, D, nu) for s in speeds]
            )
            vec = cd_speed_np(kind, speeds, D, nu, 0.9, flat_re[t0:t1], flat_cd[t0:t1])
            assert np.allclose(comp, vec, rtol=1e-12, atol=0.0), kind


def test_cd_speed_limits_and_degenerate_inputs():
    flat_re, flat_cd, t0, t1 = flat_tables()
    f = dc.cd_speed
    # ν = 0 gives each model's Re -> inf limit (check_for_model rejects it beforehand)
    assert f(0, 0.0, flat_re, flat_cd, t0, t1, 2.0, 0.1, 0.0) == pytest.approx(1.18 * 2.0)
    assert f(1, 0.0, flat_re, flat_cd, t0, t1, 2.0, 0.1, 0.0) == pytest.approx(1.2 * 2.0)
    assert f(2, 0.7, flat_re, flat_cd, t0, t1, 2.0, 0.1, 0.0) == pytest.approx(0.7 * 2.0)
    assert f(3, 0.0, flat_re, flat_cd, t0, t1, 2.0, 0.1, 0.0) == pytest.approx(0.678 * 2.0)
    assert cd_speed_np("table", 2.0, 0.1, 0.0, 0.0, flat_re[t0:], flat_cd[t0:]) == pytest.approx(
        0.678 * 2.0
    )
    assert f(0, 0.0, flat_re, flat_cd, t0, t1, 2.0, 0.0, 1e-6) == 0.0  # D = 0: no strip
    assert math.isnan(f(3, 0.0, flat_re, flat_cd, 2, 2, 2.0, 0.1, 1e-6))  # empty table
    assert math.isnan(f(0, 0.0, flat_re, flat_cd, t0, t1, math.nan, 0.1, 1e-6))


def test_cd_speed_table_low_end_is_held():
    flat_re, flat_cd, t0, t1 = flat_tables()
    # Re = s D / ν below 1.02e4 -> C_d = 1.208 (first DNV row), not the dummy table before it
    s, D, nu = 0.01, 0.1, 1e-6  # Re = 1000
    assert dc.cd_speed(3, 0.0, flat_re, flat_cd, t0, t1, s, D, nu) == pytest.approx(1.208 * s)


def test_modules_import_without_numba():
    code = (
        "import sys, hydroarm.hydro.drag_coefficient, hydroarm.hydro.environment; "
        "print('numba' in sys.modules)"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "False"


# ------------------------------------------------------------------ warnings
def dynamics_like_call(re_max: float, where: str = "link 'upper' segment 0") -> bool:
    """Stands for a dynamics function that calls warn_reynolds once with its max Re."""
    return warn_reynolds("white", re_max, where)


def test_warn_reynolds_only_beyond_range():
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        assert warn_reynolds("white", 1.5e5, "x") is False
        assert warn_reynolds("cheng", 2e5, "x") is False
        assert warn_reynolds("table", 1e9, "x") is False
        assert warn_reynolds("white", math.nan, "x") is False


def test_warn_reynolds_message_attributes_and_location():
    with warnings.catch_warnings(record=True) as rec:
        warnings.simplefilter("always")
        line = inspect.currentframe().f_lineno + 1
        assert dynamics_like_call(3.4e5, "link 'forearm' segment 1") is True
    assert len(rec) == 1
    w = rec[0]
    assert issubclass(w.category, ReynoldsRangeWarning)
    assert issubclass(ReynoldsRangeWarning, UserWarning)
    msg = str(w.message)
    # the largest Re met, to 3 digits (not rounded up to its decade)
    assert "link 'forearm' segment 1" in msg and "white" in msg
    assert "Reynolds number up to 3.4e+05 exceeds" in msg and "1e+06" not in msg
    assert w.message.re_max == 3.4e5 and w.message.kind == "white"
    # stacklevel=2 (default): attributed to the line that called the dynamics function
    assert w.filename == __file__ and w.lineno == line


def test_warn_reynolds_once_per_location_with_default_filter():
    with warnings.catch_warnings(record=True) as rec:
        warnings.simplefilter("default")
        for re_max in (3.0e5, 3.0e5, 3.5e5, 3.5e5, 2.0e6):
            dynamics_like_call(re_max)
    # one per location and message: each distinct largest Re once (the exact Re is stated)
    assert len(rec) == 3
    assert [w.message.re_max for w in rec] == [3.0e5, 3.5e5, 2.0e6]


def test_one_reynolds_warning_per_segment_keeps_the_largest_re():
    from hydroarm.hydro.drag_coefficient import one_reynolds_warning_per_segment

    with warnings.catch_warnings(record=True) as rec:
        warnings.simplefilter("always")
        with one_reynolds_warning_per_segment():
            dynamics_like_call(2.5e5, "links[0] ('a').hydro.segments[0]")
            warnings.warn("something else", UserWarning, stacklevel=1)
            dynamics_like_call(3.75e5, "links[0] ('a').hydro.segments[0]")
            dynamics_like_call(2.1e5, "links[1] ('b').hydro.segments[0]")
    msgs = [str(w.message) for w in rec]
    assert len(msgs) == 3
    assert "links[0] ('a').hydro.segments[0]: Reynolds number up to 3.75e+05" in msgs[0]
    assert msgs[1] == "something else"
    assert "links[1] ('b').hydro.segments[0]: Reynolds number up to 2.1e+05" in msgs[2]
    assert [w.message.re_max for w in (rec[0], rec[2])] == [3.75e5, 2.1e5]
