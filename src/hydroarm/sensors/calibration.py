"""Calibration of an FSR pad: least-squares fits of (force, reading) samples.

Two laws, in the total force on the pad F_t = F + F_p (applied force plus the depth preload):

- ``"power"``: R = k·F_t^-n, fitted as a straight line ln R = ln k - n·ln F_t (least squares
  in ln R: relative errors weigh alike);
- ``"conductance"``: G = 1/R = g0 + s·F_t, fitted as a straight line in G (the "roughly 1/R"
  law, and what the op-amp read-out measures).

The preload is subtracted again when a calibrated pad turns a reading into a force, so a pad
calibrated at depth against known applied loads reads the applied force.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Literal

import numpy as np

from hydroarm.sensors.readout import Readout
from hydroarm.validation import InputError

Law = Literal["power", "conductance"]
LAWS: tuple[str, ...] = ("power", "conductance")
#: Fewest usable samples a calibration accepts.
MIN_SAMPLES = 3
#: Readings at or above this resistance (Ω) count as open (pad below actuation): excluded.
OPEN_RESISTANCE = 1e6
#: Smallest resistance (Ω) the inverse laws are evaluated at (keeps forces finite).
_R_FLOOR = 1e-3


@dataclass(frozen=True)
class Calibration:
    """A fitted law and its quality. ``params``: (k in Ω·N^n, n) for "power", (g0 in S,
    s in S/N) for "conductance"; ``preload`` (N) is subtracted by :meth:`force`.

    Quality, over the samples used: ``r2`` (coefficient of determination in the fitted
    variable, ln R or G), ``rms_error`` and ``max_error`` (N, of the force the fit gives back
    for each sample's reading), ``rms_relative_error`` (of the total force). ``used`` and
    ``excluded`` count the samples (excluded: open readings or zero total force).
    """

    law: str
    params: tuple[float, float]
    preload: float = 0.0
    r2: float = 1.0
    rms_error: float = 0.0
    max_error: float = 0.0
    rms_relative_error: float = 0.0
    used: int = 0
    excluded: int = 0
    force_range: tuple[float, float] = (0.0, math.inf)
    residuals: tuple[float, ...] = field(default=(), repr=False)

    def total_force(self, resistance) -> np.ndarray:
        """Total force on the pad (N) the law gives for ``resistance`` (Ω; inf: 0 N)."""
        R = np.asarray(resistance, dtype=float)
        if np.isnan(R).any() or (R < 0).any():
            raise InputError("resistance must be >= 0 Ω (inf: open circuit), never NaN")
        return law_force(self.law, self.params, R)

    def force(self, resistance) -> np.ndarray:
        """Applied force (N) for ``resistance`` (Ω): the law's total force less the preload.
        Not clipped: noise about zero load gives small negative values (at most -preload)."""
        return self.total_force(resistance) - self.preload

    def resistance(self, force) -> np.ndarray:
        """Resistance (Ω) the law gives for an applied ``force`` (N); inf where the
        conductance law gives G <= 0."""
        F = np.asarray(force, dtype=float) + self.preload
        if not np.isfinite(F).all() or (F < 0).any():
            raise InputError("force + preload must be finite and >= 0 N")
        a, b = self.params
        if self.law == "power":
            with np.errstate(divide="ignore"):
                return a * np.power(F, -b)
        G = a + b * F
        with np.errstate(divide="ignore"):
            return np.where(G > 0, 1.0 / np.where(G > 0, G, 1.0), np.inf)

    def to_dict(self) -> dict:
        """Plain values for reports and JSON."""
        names = ("k_ohm", "n") if self.law == "power" else ("g0_siemens", "s_siemens_per_newton")
        return {
            "law": self.law,
            "params": dict(zip(names, self.params, strict=True)),
            "preload_n": self.preload,
            "r2": self.r2,
            "rms_error_n": self.rms_error,
            "max_error_n": self.max_error,
            "rms_relative_error": self.rms_relative_error,
            "samples_used": self.used,
            "samples_excluded": self.excluded,
            "force_range_n": list(self.force_range),
        }


def law_force(law: str, params, resistance) -> np.ndarray:
    """Total force (N) of a law for ``resistance`` (Ω); ``params`` may be arrays that
    broadcast with it (one law per pad). Open (inf) readings give 0 N (power law) or the
    conductance law's zero-conductance force."""
    a, b = params
    R = np.maximum(resistance, _R_FLOOR)
    if law == "power":
        with np.errstate(divide="ignore", over="ignore"):
            return np.power(R / a, -1.0 / b)
    with np.errstate(divide="ignore"):
        G = 1.0 / R
    return (G - a) / b


def calibrate(
    force,
    reading,
    *,
    law: Law = "power",
    preload: float = 0.0,
    readout: Readout | None = None,
    open_resistance: float = OPEN_RESISTANCE,
) -> Calibration:
    """Fit ``law`` to samples of applied ``force`` (N) and ``reading`` (Ω, or ADC counts
    with ``readout``) by least squares, in the total force ``force + preload`` (N).

    Samples with an open reading (>= ``open_resistance``) or zero total force are excluded
    and counted. InputError (one line) for a negative or non-finite force, a bad reading,
    fewer than 3 usable samples, all samples at one force, or readings that do not fall as
    the force rises.
    """
    if law not in LAWS:
        raise InputError(f"law must be one of {', '.join(LAWS)}, got {law!r}")
    if isinstance(preload, bool) or not isinstance(preload, int | float | np.floating):
        raise InputError(f"preload must be a number (N), got {preload!r}")
    if not math.isfinite(preload) or preload < 0:
        raise InputError(f"preload must be finite and >= 0 N, got {preload}")
    try:
        F = np.asarray(force, dtype=float).ravel()
    except (TypeError, ValueError):
        raise InputError(f"force must be an array of numbers (N), got {force!r}") from None
    if readout is not None:
        R = np.asarray(readout.resistance(reading), dtype=float).ravel()
    else:
        try:
            R = np.asarray(reading, dtype=float).ravel()
        except (TypeError, ValueError):
            raise InputError(f"reading must be an array of numbers (Ω), got {reading!r}") from None
    if F.size != R.size:
        raise InputError(f"force has {F.size} samples but reading has {R.size}")
    if not np.isfinite(F).all():
        raise InputError(f"force[{int(np.argmin(np.isfinite(F)))}] is not finite")
    if (F < 0).any():
        i = int(np.argmax(F < 0))
        raise InputError(f"force[{i}] = {F[i]:g} N: calibration loads must be >= 0 N")
    if np.isnan(R).any() or (R <= 0).any():
        i = int(np.argmax(np.isnan(R) | (R <= 0)))
        raise InputError(f"reading[{i}] = {R[i]:g} Ω: resistances must be > 0")
    Ft = F + float(preload)
    ok = (open_resistance > R) & (Ft > 0)
    used, excluded = int(ok.sum()), int((~ok).sum())
    if used < MIN_SAMPLES:
        raise InputError(
            f"calibration needs at least {MIN_SAMPLES} samples with the pad actuated, got "
            f"{used} ({excluded} open or at zero force excluded)"
        )
    Ft, R = Ft[ok], R[ok]
    if np.ptp(Ft) <= 1e-9 * np.max(Ft):
        raise InputError(
            f"all {used} samples are at one force ({Ft[0] - preload:g} N applied): the slope "
            "of the law is undetermined; load the pad at two forces or more"
        )
    if law == "power":
        x, y = np.log(Ft), np.log(R)
    else:
        x, y = Ft, 1.0 / R
    A = np.column_stack([np.ones_like(x), x])
    (c0, c1), *_ = np.linalg.lstsq(A, y, rcond=None)
    if law == "power":
        params = (float(math.exp(c0)), float(-c1))
        if params[1] <= 0:
            raise InputError(
                f"the fitted exponent n = {params[1]:.3g} is not > 0: the readings do not fall "
                "as the force rises (not an FSR, or forces and readings mismatched)"
            )
    else:
        params = (float(c0), float(c1))
        if params[1] <= 0:
            raise InputError(
                f"the fitted slope s = {params[1]:.3g} S/N is not > 0: the conductance does not "
                "rise with the force (not an FSR, or forces and readings mismatched)"
            )
    fit = c0 + c1 * x
    ss_res = float(np.sum((y - fit) ** 2))
    ss_tot = float(np.sum((y - y.mean()) ** 2))
    r2 = 1.0 - ss_res / ss_tot if ss_tot > 0 else 1.0
    back = law_force(law, params, R)
    err = back - Ft
    return Calibration(
        law=law,
        params=params,
        preload=float(preload),
        r2=float(r2),
        rms_error=float(np.sqrt(np.mean(err**2))),
        max_error=float(np.max(np.abs(err))),
        rms_relative_error=float(np.sqrt(np.mean((err / Ft) ** 2))),
        used=used,
        excluded=excluded,
        force_range=(float(Ft.min() - preload), float(Ft.max() - preload)),
        residuals=tuple(float(e) for e in err),
    )


__all__ = ["LAWS", "Calibration", "calibrate", "law_force"]
