"""Drag coefficient C_d(Re) of a smooth circular cylinder in cross-flow, Re = |v_n| D / ν.

Correlations (sources: docs/hydrodynamics.md):

- White (1991), subcritical, valid for Re < 2e5:
  C_d = 1.18 + 6.8 Re^-0.89 + 1.96 Re^-0.5 - 0.0004 Re / (1 + 3.64e-7 Re²)
- Cheng (2013), valid for Re <= 2e5:
  C_d = 11 Re^-0.75 + 0.9 (1 - exp(-1000/Re)) + 1.2 (1 - exp(-(Re/4500)^0.7))
- constant C_d;
- a table (Re, C_d), interpolated linearly in log10(Re) and held constant beyond its ends, e.g.
  the packaged DNV-RP-C205 curve through the drag crisis (``load_dnv_table``).

Strip theory needs C_d(Re)·|v_n| (the force per length is ½ ρ D [C_d |v_n|] v_n): ``cd_speed``
evaluates it with the powers of the speed multiplied through, so it is finite, and 0, at
|v_n| = 0, where White's and Cheng's C_d are infinite. ``cd_speed`` is compiled with Numba on
first use (importing this module does not import Numba); ``cd_speed_np`` is its NumPy twin.

``finite_length_factor`` is DNV-RP-C205's reduction factor κ(L/D) for subcritical flow.
"""

from __future__ import annotations

import contextlib
import math
import warnings
from collections.abc import Iterator
from importlib import resources

import numpy as np

from hydroarm.errors import ReynoldsRangeWarning
from hydroarm.model.model import DRAG_KINDS
from hydroarm.validation import InputError

WHITE = DRAG_KINDS.index("white")
CHENG = DRAG_KINDS.index("cheng")
CONSTANT = DRAG_KINDS.index("constant")
TABLE = DRAG_KINDS.index("table")

RE_MAX_WHITE = 2.0e5  # White (1991): Re < 2e5
RE_MAX_CHENG = 2.0e5  # Cheng (2013): Re <= 2e5

# DNV-RP-C205, reduction factor κ for a finite cylinder (subcritical flow); L/D = ∞ gives 1.0
KAPPA_L_OVER_D = (2.0, 5.0, 10.0, 20.0, 40.0, 50.0, 100.0)
KAPPA_SUBCRITICAL = (0.58, 0.62, 0.68, 0.74, 0.82, 0.87, 0.98)


# ------------------------------------------------------------------------ correlations
def _re_array(re, name: str = "re") -> np.ndarray:
    try:
        arr = np.asarray(re, dtype=float)
    except (TypeError, ValueError):
        raise InputError(f"{name} must be numbers, got {re!r}") from None
    if np.any(arr < 0):
        raise InputError(f"{name} must be >= 0, got {arr[arr < 0].ravel()[0]:g}")
    return arr


def _out(x: np.ndarray):
    return float(x) if x.ndim == 0 else x


def cd_white(re):
    """White (1991) C_d at Reynolds number(s) ``re`` (>= 0; C_d = inf at Re = 0)."""
    r = _re_array(re)
    with np.errstate(divide="ignore"):
        cd = 1.18 + 6.8 * r**-0.89 + 1.96 * r**-0.5 - 0.0004 * r / (1.0 + 3.64e-7 * r * r)
    return _out(cd)


def cd_cheng(re):
    """Cheng (2013) C_d at Reynolds number(s) ``re`` (>= 0; C_d = inf at Re = 0)."""
    r = _re_array(re)
    with np.errstate(divide="ignore"):
        cd = 11.0 * r**-0.75 - 0.9 * np.expm1(-1000.0 / r) - 1.2 * np.expm1(-((r / 4500.0) ** 0.7))
    return _out(cd)


def _check_table(table_re, table_cd) -> tuple[np.ndarray, np.ndarray]:
    try:
        tr = np.asarray(table_re, dtype=float)
        tc = np.asarray(table_cd, dtype=float)
    except (TypeError, ValueError):
        raise InputError("a drag table's table_re and table_cd must be numbers") from None
    if tr.ndim != 1 or tr.shape != tc.shape or tr.shape[0] < 1:
        raise InputError(
            f"a drag table needs 1-D table_re and table_cd of the same length >= 1, got shapes "
            f"{tr.shape} and {tc.shape}"
        )
    if not (np.all(np.isfinite(tr)) and np.all(np.isfinite(tc))):
        raise InputError("a drag table must hold finite numbers")
    if np.any(tr <= 0) or np.any(np.diff(tr) <= 0):
        raise InputError("a drag table's Reynolds numbers must be positive and increasing")
    return tr, tc


def cd_table(re, table_re, table_cd):
    """C_d from a table: linear in log10(Re) between the rows, held constant beyond the ends;
    exactly ``table_cd[k]`` at ``re == table_re[k]``."""
    r = _re_array(re)
    tr, tc = _check_table(table_re, table_cd)
    with np.errstate(divide="ignore"):
        cd = np.interp(np.log10(r), np.log10(tr), tc)
    k = np.clip(np.searchsorted(tr, r), 0, tr.shape[0] - 1)
    cd = np.where(tr[k] == r, tc[k], cd)
    return _out(np.asarray(cd, dtype=float))


def load_dnv_table() -> tuple[np.ndarray, np.ndarray]:
    """The packaged DNV-RP-C205 cylinder curve ``(re, cd)`` (data/cylinder_cd_dnv.csv)."""
    text = resources.files("hydroarm.hydro").joinpath("data/cylinder_cd_dnv.csv").read_text()
    re, cd = [], []
    for line in text.splitlines():
        line = line.split("#", 1)[0].strip()
        if not line or line.lower().startswith("reynolds"):
            continue
        a, b = line.split(",")
        re.append(float(a))
        cd.append(float(b))
    return np.array(re), np.array(cd)


def finite_length_factor(L_over_D):
    """DNV-RP-C205 reduction factor κ(L/D) for a cylinder of finite length, subcritical flow.

    Linear in log(L/D) between the tabulated L/D = 2, 5, 10, 20, 40, 50, 100 (κ = 0.58 ... 0.98;
    the points are roughly evenly spaced in log(L/D)). Held at 0.58 below L/D = 2 (such stubby
    bodies are better modelled with lumped drag) and at 0.98 above 100: the table's next entry
    is L/D = ∞ → 1.0, with no rule in between, so only an infinite L/D gives 1.0 (pure strip
    theory, the default, is that limit). L/D must be > 0.
    """
    try:
        x = np.asarray(L_over_D, dtype=float)
    except (TypeError, ValueError):
        raise InputError(f"L_over_D must be numbers, got {L_over_D!r}") from None
    if np.any(np.isnan(x)) or np.any(x <= 0):
        raise InputError(f"L_over_D must be > 0, got {L_over_D!r}")
    kappa = np.interp(np.log(x), np.log(KAPPA_L_OVER_D), KAPPA_SUBCRITICAL)
    kappa = np.where(np.isinf(x), 1.0, kappa)
    return _out(np.asarray(kappa, dtype=float))


def _kind_name(kind) -> str:
    if isinstance(kind, int | np.integer) and not isinstance(kind, bool):
        if 0 <= int(kind) < len(DRAG_KINDS):
            return DRAG_KINDS[int(kind)]
    elif kind in DRAG_KINDS:
        return kind
    raise InputError(f"unknown drag kind {kind!r}; kinds: {', '.join(DRAG_KINDS)}")


def _check_cd(cd) -> float:
    if cd is None or isinstance(cd, bool) or not isinstance(cd, int | float | np.number):
        raise InputError(f"a constant drag model needs cd, a finite number >= 0, got {cd!r}")
    if not math.isfinite(cd) or cd < 0:
        raise InputError(f"a constant drag model needs cd, a finite number >= 0, got {cd!r}")
    return float(cd)


def drag_coefficient(kind, re, cd=None, table_re=None, table_cd=None):
    """C_d(Re) for a drag ``kind`` ("white", "cheng", "constant" with ``cd``, "table" with
    ``table_re``/``table_cd``; or the index into DRAG_KINDS)."""
    name = _kind_name(kind)
    if name == "white":
        return cd_white(re)
    if name == "cheng":
        return cd_cheng(re)
    if name == "constant":
        c = _check_cd(cd)
        return _out(np.full_like(_re_array(re), c))
    if table_re is None or table_cd is None:
        raise InputError("a table drag model needs table_re and table_cd")
    return cd_table(re, table_re, table_cd)


def valid_reynolds_range(kind) -> tuple[float, float]:
    """Reynolds numbers ``(lo, hi)`` where a correlation holds: white Re < 2e5, cheng
    Re <= 2e5, constant and table (0, inf). Below the range nothing is flagged: C_d·|v_n| stays
    finite as Re → 0."""
    name = _kind_name(kind)
    if name == "white":
        return (0.0, RE_MAX_WHITE)
    if name == "cheng":
        return (0.0, RE_MAX_CHENG)
    return (0.0, math.inf)


# ------------------------------------------------------------------------ C_d · speed
def _cd_speed(kind, cd_const, table_re, table_cd, t0, t1, speed, D, nu):
    """C_d(Re)·|speed| (m/s), Re = |speed| D / ν (D in m, ν in m²/s); see ``cd_speed``."""
    s = abs(speed)
    if s == 0.0 or D <= 0.0:
        return 0.0
    if kind == CONSTANT:
        return cd_const * s
    if nu <= 0.0:  # the Re -> inf limit of each model
        if kind == WHITE:
            return 1.18 * s
        if kind == CHENG:
            return 1.2 * s
        if kind == TABLE and t1 > t0:
            return table_cd[t1 - 1] * s
        return math.nan
    g = D / nu
    re = s * g
    if kind == WHITE:
        return (
            1.18 * s
            + 6.8 * g**-0.89 * s**0.11
            + 1.96 * math.sqrt(s / g)
            - 0.0004 * re * s / (1.0 + 3.64e-7 * re * re)
        )
    if kind == CHENG:
        x = 1000.0 / re if re > 0.0 else math.inf
        return (
            11.0 * g**-0.75 * s**0.25
            - 0.9 * math.expm1(-x) * s
            - 1.2 * math.expm1(-((re / 4500.0) ** 0.7)) * s
        )
    if kind == TABLE and t1 > t0:
        if re <= table_re[t0]:
            c = table_cd[t0]
        elif re >= table_re[t1 - 1]:
            c = table_cd[t1 - 1]
        else:
            lo = t0
            hi = t1 - 1
            while hi - lo > 1:  # table_re[lo] <= re < table_re[hi]
                mid = (lo + hi) // 2
                if table_re[mid] <= re:
                    lo = mid
                else:
                    hi = mid
            x0 = math.log10(table_re[lo])
            slope = (table_cd[lo + 1] - table_cd[lo]) / (math.log10(table_re[lo + 1]) - x0)
            c = slope * (math.log10(re) - x0) + table_cd[lo]
        return c * s
    return math.nan


def cd_speed_np(kind_name, speed, D, nu, cd=0.0, table_re=None, table_cd=None):
    """NumPy-vectorised ``cd_speed``: C_d(Re)·|speed| (m/s) with Re = |speed| D / ν; speed,
    D (m) and ν (m²/s) broadcast. For tests and plots."""
    name = _kind_name(kind_name)
    s, D, nu = np.broadcast_arrays(*(np.asarray(a, dtype=float) for a in (speed, D, nu)))
    s = np.abs(s)
    out = np.zeros(s.shape)
    live = (s != 0.0) & (D > 0.0)
    if name == "constant":
        out = np.where(live, _check_cd(cd) * s, 0.0)
        return _out(out)
    if name == "table":
        if table_re is None or table_cd is None:
            raise InputError("a table drag model needs table_re and table_cd")
        tr, tc = _check_table(table_re, table_cd)
    limit = live & (nu <= 0.0)
    m = live & (nu > 0.0)
    sm, g = s[m], D[m] / nu[m]
    re = sm * g
    with np.errstate(divide="ignore", over="ignore", invalid="ignore"):
        if name == "white":
            out[limit] = 1.18 * s[limit]
            out[m] = (
                1.18 * sm
                + 6.8 * g**-0.89 * sm**0.11
                + 1.96 * np.sqrt(sm / g)
                - 0.0004 * re * sm / (1.0 + 3.64e-7 * re * re)
            )
        elif name == "cheng":
            out[limit] = 1.2 * s[limit]
            out[m] = (
                11.0 * g**-0.75 * sm**0.25
                - 0.9 * np.expm1(-1000.0 / re) * sm
                - 1.2 * np.expm1(-((re / 4500.0) ** 0.7)) * sm
            )
        else:
            out[limit] = tc[-1] * s[limit]
            out[m] = np.asarray(cd_table(re, tr, tc)) * sm
    out[np.isnan(s)] = np.nan
    return _out(out)


def __getattr__(name: str):
    # cd_speed is compiled on first access, so importing this module stays free of Numba.
    if name == "cd_speed":
        from hydroarm.jit import kernel

        fn = kernel(_cd_speed)
        fn.__doc__ = _CD_SPEED_DOC
        globals()["cd_speed"] = fn
        return fn
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


def __dir__() -> list[str]:
    return sorted(list(globals()) + ["cd_speed"])


_CD_SPEED_DOC = """cd_speed(kind, cd_const, table_re, table_cd, t0, t1, speed, D, nu) -> float

Compiled (Numba, allocation-free) C_d(Re)·|speed| in m/s, Re = |speed| D / ν, for the
strip-theory kernel: the drag per unit length is -½ ρ D cd_speed(...) v_n.

kind is the index into DRAG_KINDS (0 white, 1 cheng, 2 constant with cd_const, 3 table with
rows table_re[t0:t1], table_cd[t0:t1], as PackedModel.table_re/table_cd and seg_table).
The speed powers are multiplied through (White: 1.18 s + 6.8 (D/ν)^-0.89 s^0.11
+ 1.96 (D/ν)^-0.5 s^0.5 - 0.0004 Re s / (1 + 3.64e-7 Re²); Cheng: 11 (D/ν)^-0.75 s^0.25 + ...),
so the result is finite and tends to 0 as speed -> 0; speed 0 (or D <= 0) returns 0.0.
ν <= 0 gives each model's Re -> inf limit (white 1.18 s, cheng 1.2 s, table its last C_d s);
Environment.check_for_model rejects that case for white, cheng and table beforehand.
An empty table or unknown kind returns NaN.
"""


# ------------------------------------------------------------------------ warnings


def warn_reynolds(kind, re_max: float, where: str, stacklevel: int = 2) -> bool:
    """Issue a ReynoldsRangeWarning if ``re_max`` exceeds ``kind``'s valid range; return whether
    it did. ``where`` names the link and segment. ``stacklevel`` is as for ``warnings.warn``,
    counted from the caller of this function (2: the caller's caller, i.e. the user line that
    called the dynamics function).

    The message states the largest Reynolds number met, to 3 significant digits (the exact
    value is in the warning's ``re_max``); Python's default filter shows each distinct message
    once per calling line. A run (hydroarm.simulate) issues one per segment, with the run's
    largest Re (one_reynolds_warning_per_segment).
    """
    name = _kind_name(kind)
    lo, hi = valid_reynolds_range(name)
    re_max = float(re_max)
    if not re_max > hi:
        return False
    w = ReynoldsRangeWarning(
        f"{where}: Reynolds number up to {re_max:.3g} exceeds the {name} C_d correlation's "
        f"range (Re {'<' if name == 'white' else '<='} {hi:.0e}); C_d is extrapolated there"
    )
    w.kind, w.re_max, w.where = name, re_max, where
    warnings.warn(w, stacklevel=stacklevel + 1)
    return True


#: the warnings registry of the re-issued warnings: the "default" filter shows each message
#: once per source line, as for a warning issued there directly
_REISSUED: dict = {}


@contextlib.contextmanager
def one_reynolds_warning_per_segment() -> Iterator[None]:
    """Hold the warnings of the block, then issue them again (through the filters, at their
    own source lines) with the ReynoldsRangeWarnings merged: one per correlation and segment,
    the one with the largest Re; every other warning as it was, in order."""
    held: list[warnings.WarningMessage] = []
    try:
        with warnings.catch_warnings(record=True) as held:
            warnings.simplefilter("always")
            yield
    finally:
        _reissue_merged(held)


def _reissue_merged(held: list[warnings.WarningMessage]) -> None:
    def key(w: warnings.WarningMessage) -> tuple[str, str] | None:
        m = w.message
        if isinstance(m, ReynoldsRangeWarning) and hasattr(m, "where"):
            return (m.kind, m.where)
        return None

    largest: dict[tuple[str, str], warnings.WarningMessage] = {}
    for w in held:
        k = key(w)
        if k is not None and (k not in largest or w.message.re_max > largest[k].message.re_max):
            largest[k] = w
    done: set[tuple[str, str]] = set()
    for w in held:
        k = key(w)
        if k is not None:
            if k in done:
                continue
            done.add(k)
            w = largest[k]
        warnings.warn_explicit(
            w.message, w.category, w.filename, w.lineno, registry=_REISSUED, source=w.source
        )
