"""The FSR 400 model, the read-out chain and calibration (hydroarm.sensors)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from hydroarm.sensors import (
    ADC,
    DATASHEET_CURVE,
    FSR,
    Divider,
    FSRStream,
    Readout,
    TransimpedanceAmp,
    calibrate,
    hydrostatic_preload,
)
from hydroarm.sensors.fsr import G0, POWER_K, POWER_N, temperature_factor
from hydroarm.validation import InputError

PTS = np.array(DATASHEET_CURVE)
F_PTS, R_PTS = PTS[:, 0], PTS[:, 1]


# ---- the read-out chain: exact arithmetic ---------------------------------------------------


def test_divider_arithmetic_exact():
    d = Divider(supply=5.0, r_m=10e3)
    assert d.voltage(10e3) == 2.5  # R_FSR = R_M: half the supply
    assert d.voltage(2e3) == 5.0 * 10e3 / 12e3
    assert d.voltage(0.0) == 5.0
    assert d.voltage(np.inf) == 0.0  # open pad
    np.testing.assert_array_equal(d.voltage([10e3, 30e3]), [2.5, 1.25])
    assert d.resistance(2.5) == 10e3
    assert d.resistance(1.25) == 30e3
    assert d.resistance(0.0) == np.inf and d.resistance(-1.0) == np.inf
    assert d.resistance(5.0) == 0.0 and d.resistance(6.0) == 0.0
    R = np.geomspace(10.0, 1e8, 50)
    np.testing.assert_allclose(d.resistance(d.voltage(R)), R, rtol=1e-9)
    assert d.current(1e3) == 5.0 / 11e3 and d.current(np.inf) == 0.0


def test_adc_arithmetic_exact():
    a = ADC(bits=10, v_ref=5.0)
    assert a.levels == 1024 and a.max_count == 1023 and a.lsb == 5.0 / 1024
    assert a.counts(2.5) == 512
    assert a.counts(5.0 * 10e3 / 12e3) == 853  # 4.1667 V: floor(853.33)
    assert a.counts(0.0) == 0 and a.counts(-0.3) == 0
    assert a.counts(5.0) == 1023 and a.counts(7.0) == 1023  # clipped at full scale
    k = np.arange(1, 1024)
    np.testing.assert_array_equal(a.counts(k * a.lsb), k)  # bin edges: exact powers of two
    np.testing.assert_array_equal(a.counts(k * a.lsb - a.lsb / 4), k - 1)
    assert a.voltage(512) == 512.5 * 5.0 / 1024  # middle of the bin
    assert a.voltage(np.int64(0)) == 0.5 * a.lsb
    assert a.counts(2.5).dtype == np.int64
    one = ADC(bits=1, v_ref=2.0)
    assert one.counts(0.99) == 0 and one.counts(1.0) == 1 and one.counts(2.0) == 1


def test_readout_chain_counts_and_inverse():
    ro = Readout(Divider(), ADC())
    R = 1250.0  # 1 kg on the typical part
    V = 5.0 * 10e3 / (10e3 + R)
    assert ro.counts(R) == math.floor(V / (5.0 / 1024)) == 910
    Vm = (910 + 0.5) * 5.0 / 1024
    assert ro.resistance(910) == pytest.approx(10e3 * (5.0 - Vm) / Vm, rel=1e-15)
    # every code maps back to a finite resistance > 0 (mid-bin), and to a force without NaN
    codes = np.arange(1024)
    Rb = ro.resistance(codes)
    assert np.all(np.isfinite(Rb)) and np.all(Rb > 0)
    F = ro.force(codes, FSR())
    assert np.all(np.isfinite(F)) and np.all(F >= 0)
    assert np.all(np.diff(F) >= 0)  # more counts, more force


def test_transimpedance_amp():
    tia = TransimpedanceAmp(v_ref=-1.0, r_g=3.3e3, v_min=0.0, v_max=5.0)
    assert tia.voltage(1650.0) == 2.0  # -(-1 V)·3.3 kΩ / 1.65 kΩ
    assert tia.voltage(500.0) == 5.0  # 6.6 V clipped at the rail
    assert tia.voltage(np.inf) == 0.0
    assert tia.resistance(2.0) == 1650.0 and tia.resistance(0.0) == np.inf
    # linear in conductance: doubling the conductance doubles the output
    assert tia.voltage(2000.0) == 2 * tia.voltage(4000.0)
    codes = np.arange(1024)
    F = Readout(tia, ADC()).force(codes, FSR())
    assert np.all(np.isfinite(F))


# ---- the sensor -----------------------------------------------------------------------------


def test_default_curve_goes_through_the_datasheet_points():
    fsr = FSR()
    np.testing.assert_allclose(fsr.resistance(F_PTS), R_PTS, rtol=1e-12)
    np.testing.assert_allclose(fsr.force(R_PTS), F_PTS, rtol=1e-12)
    # between two points: a straight line in log-log (R at the geometric mean force is the
    # geometric mean resistance)
    Fm = math.sqrt(F_PTS[3] * F_PTS[4])
    assert float(fsr.resistance(Fm)) == pytest.approx(math.sqrt(R_PTS[3] * R_PTS[4]), rel=1e-12)
    F = np.geomspace(fsr.actuation_force, fsr.saturation_force, 400)
    assert np.all(np.diff(fsr.resistance(F)) < 0)
    assert F_PTS[0] == pytest.approx(0.020 * G0) and F_PTS[-1] == pytest.approx(10 * G0)


def test_actuation_and_saturation():
    fsr = FSR()
    assert fsr.actuation_force == pytest.approx(0.196133)  # 20 g, "about 0.2 N"
    np.testing.assert_array_equal(fsr.resistance([0.0, 0.1, 0.19]), 10e6)  # open
    assert float(fsr.resistance(fsr.actuation_force)) == pytest.approx(30e3)
    np.testing.assert_allclose(fsr.resistance([98.0665, 150.0, 1e4]), 250.0, rtol=1e-14)  # sat.
    assert float(fsr.force(100.0)) == pytest.approx(98.0665)  # below R(sat): the saturation
    assert float(fsr.force(5e6)) == 0.0  # above R(actuation): no force
    unsat = FSR(saturation_force=None)
    assert float(unsat.resistance(200.0)) < 250.0  # the last segment, extrapolated


def test_power_law_defaults_are_the_least_squares_fit_of_the_points():
    n, lnk = np.polyfit(np.log(F_PTS), np.log(R_PTS), 1)
    assert -n == pytest.approx(POWER_N, rel=1e-12)
    assert math.exp(lnk) == pytest.approx(POWER_K, rel=1e-12)
    # the reference's fit in grams, R[kΩ] = 211.5·F[g]^-0.742, to the digitisation (0.4 %)
    grams = F_PTS / G0 * 1000
    ref = 211.5e3 * grams**-0.742
    power = FSR.ideal(law="power")
    np.testing.assert_allclose(power.resistance(F_PTS[:-1]), ref[:-1], rtol=0.006)
    # and the reference's misfits of that law: +31 % at 20 g, -14 % at 50 g and 100 g
    miss = R_PTS / power.curve(F_PTS) - 1
    assert miss[0] == pytest.approx(0.31, abs=0.01)
    assert miss[1] == pytest.approx(-0.14, abs=0.01) and miss[2] == pytest.approx(-0.14, abs=0.01)


@pytest.mark.parametrize("law", ["loglog", "power"])
def test_force_inverts_resistance(law):
    fsr = FSR(law=law, part_factor=1.2, temperature=60.0, depth=30.0)
    F = np.geomspace(0.05, 60.0, 300)
    np.testing.assert_allclose(fsr.force(fsr.resistance(F)), F, rtol=1e-10)


def test_hysteresis_sign_and_size():
    fsr = FSR.ideal(hysteresis=0.10)
    up = np.linspace(1.0, 10.0, 91)
    down = up[::-1]
    R = fsr.reading(np.concatenate([up, down[1:]]))
    R_up, R_down = R[:91], R[90:][::-1]
    # R_F+ (increasing force) is the curve; R_F- (decreasing force) is lower
    np.testing.assert_allclose(R_up, fsr.resistance(up), rtol=1e-12)
    assert np.all(R_down[:-1] < R_up[:-1])
    # far enough below the peak the unloading branch is reached: (R_F+ - R_F-)/R_F+ = h
    h = (R_up - R_down) / R_up
    assert h[0] == pytest.approx(0.10, rel=1e-9)  # 1 N after 10 N
    assert 0 < h[85] < 0.10  # just below the peak, on the way over
    assert R[90] == R[89 + 1] and abs(R[91] / R[90] - 1) < 0.02  # no jump at the reversal
    # back up again: the loading branch returns
    R2 = fsr.reading(np.concatenate([up, down[1:], up[1:]]))
    assert R2[-1] == pytest.approx(float(fsr.resistance(10.0)), rel=1e-12)
    # switched off: no memory
    flat = FSR.ideal().reading(np.concatenate([up, down]))
    np.testing.assert_allclose(flat, FSR.ideal().resistance(np.concatenate([up, down])))


def test_preload_at_10_m_and_100_m():
    area = math.pi * 0.0051**2 / 4
    assert hydrostatic_preload(10.0) == pytest.approx(1026.0 * 9.81 * 10.0 * area, rel=1e-14)
    assert hydrostatic_preload(10.0) == pytest.approx(2.0561, abs=1e-4)  # ≈ 0.21 N per metre
    assert hydrostatic_preload(100.0) == pytest.approx(20.561, abs=1e-3)  # ≈ the 20 N range
    assert hydrostatic_preload(100.0) == pytest.approx(FSR().rated_force, rel=0.03)
    at10, at100 = FSR(depth=10.0), FSR(depth=100.0)
    assert at10.preload == hydrostatic_preload(10.0)
    # the unloaded pad at depth reads the preload; sealed, it is open
    assert float(at10.resistance(0.0)) == pytest.approx(float(FSR().resistance(2.0561112)))
    assert float(at100.resistance(0.0)) == pytest.approx(float(FSR().resistance(20.561112)))
    assert float(FSR(depth=100.0, sealed=True).resistance(0.0)) == 10e6
    assert FSR(depth=100.0, sealed=True).preload == 0.0
    # a pad at depth reads the applied force back once the preload is subtracted
    assert float(at10.force(at10.resistance(5.0))) == pytest.approx(5.0, rel=1e-10)
    assert float(at100.force(at100.resistance(5.0))) == pytest.approx(5.0, rel=1e-10)
    # freshwater and the older g = 9.80665: the formula, not a constant
    assert hydrostatic_preload(10.0, 999.1, 9.80665) == pytest.approx(
        999.1 * 9.80665 * 10 * area, rel=1e-14
    )


def test_temperature_factor():
    assert temperature_factor(25.0) == 1.0
    assert temperature_factor(-40.0) == pytest.approx(0.95)
    assert temperature_factor(85.0) == pytest.approx(0.85)
    assert temperature_factor(10.0) == pytest.approx(1 - 0.05 * 15 / 65)
    cold = FSR(temperature=-40.0)
    assert float(cold.resistance(9.80665)) == pytest.approx(0.95 * 1250.0)
    with pytest.raises(InputError, match="outside the datasheet's range"):
        FSR(temperature=100.0)


def test_drift_per_decade_of_time():
    fsr = FSR.ideal(drift=0.05)
    t = np.concatenate([[0.0], np.geomspace(0.01, 1e5, 71)])
    R = fsr.reading(np.full(t.size, 9.80665), t)
    expected = 1250.0 * (1 - 0.05 * np.log10(1 + t))
    np.testing.assert_allclose(R, expected, rtol=2e-3)  # the 10-mode fit: ±0.022 decades
    assert R[-1] < R[0]  # R falls under load: the reading creeps up
    # a load step creeps from when it is applied: 5 N added at t = 100 s to a 1 N preload
    t2 = np.linspace(0.0, 200.0, 2001)
    F2 = np.where(t2 < 100.0, 1.0, 6.0)
    R2 = fsr.reading(F2, t2)
    fresh = FSR.ideal(drift=0.05).reading(np.full(1001, 6.0), t2[1000:] - 100.0)
    aged = FSR.ideal(drift=0.05, load_age=100.0).reading(np.full(1001, 6.0), t2[1000:] - 100.0)
    assert fresh[-1] > R2[-1] > aged[-1]  # between "all fresh" and "all aged"
    # an old load barely drifts over a few seconds
    old = FSR.ideal(drift=0.05, load_age=600.0).reading(np.full(4, 9.80665), [0.0, 1, 2, 3])
    assert abs(old[-1] / old[0] - 1) < 5e-4
    assert old[0] == pytest.approx(1250.0 * (1 - 0.05 * math.log10(601)), rel=2e-3)
    # no times: no drift
    np.testing.assert_allclose(fsr.reading(np.full(5, 9.80665)), 1250.0, rtol=1e-14)


def test_noise_and_part_variation_are_seeded_and_reproducible():
    F = np.linspace(1.0, 10.0, 200)
    a, b = FSR(seed=4).reading(F), FSR(seed=4).reading(F)
    np.testing.assert_array_equal(a, b)
    assert not np.array_equal(a, FSR(seed=5).reading(F))
    rng = np.random.default_rng(9)
    c = FSR(hysteresis=0, drift=0).reading(F, rng=rng)
    ratio = np.log(c / FSR().resistance(F))
    assert abs(ratio.std() - 0.02) < 0.004 and abs(ratio.mean()) < 0.006  # σ = noise
    p1, p2 = FSR().sample_part(3), FSR().sample_part(3)
    assert p1 == p2 and p1.part_factor != 1.0
    assert float(p1.resistance(9.80665)) == pytest.approx(1250.0 * p1.part_factor)
    pop = FSR().part_factors(20_000, np.random.default_rng(0))
    assert abs(np.log(pop).std() - 0.06) < 0.002 and abs(np.log(pop).mean()) < 0.002
    assert np.all(FSR(part_variation=0).part_factors(10, rng) == 1.0)


def test_every_effect_switches_off():
    F = np.concatenate([np.linspace(0.0, 15.0, 60), np.linspace(15.0, 0.5, 60)])
    t = np.linspace(0.0, 50.0, F.size)
    ideal = FSR.ideal()
    np.testing.assert_array_equal(ideal.reading(F, t), ideal.resistance(F))
    for key, value, off in (
        ("hysteresis", 0.1, 0.0),
        ("noise", 0.02, 0.0),
        ("drift", 0.05, 0.0),
        ("part_factor", 1.3, 1.0),
        ("temperature", 0.0, None),
        ("depth", 20.0, 0.0),
    ):
        on = FSR.ideal(**{key: value})
        assert not np.allclose(on.reading(F, t), ideal.reading(F, t)), key
        np.testing.assert_array_equal(on.replace(**{key: off}).reading(F, t), ideal.reading(F, t))
    sealed = FSR.ideal(depth=20.0, sealed=True)
    np.testing.assert_array_equal(sealed.reading(F, t), ideal.reading(F, t))


def test_stream_matches_reading_and_has_per_pad_parts():
    fsr = FSR(seed=2)
    F = np.abs(np.sin(np.linspace(0, 6, 300)))[:, None] * [2.0, 8.0]
    t = np.linspace(0, 3, 300)
    R = fsr.reading(F, t)
    s = FSRStream(fsr, (2,))
    z = np.random.default_rng(2).standard_normal(F.shape)
    np.testing.assert_array_equal(np.array([s.step(F[k], t[k], z[k]) for k in range(300)]), R)
    two = FSRStream(FSR.ideal(), (2,), part_factor=[1.0, 1.5])
    np.testing.assert_allclose(two.step([9.80665, 9.80665]), [1250.0, 1875.0])


def test_never_nan():
    fsr = FSR(depth=50.0)
    for R in (0.0, 1e-9, 1.0, 1e12, np.inf):
        assert np.isfinite(fsr.force(R))
    F = fsr.reading(np.zeros(10))
    assert np.all(np.isfinite(F))
    assert np.isfinite(Divider().resistance(1e-300)) and Divider().voltage(0.0) == 5.0


# ---- calibration ----------------------------------------------------------------------------


def _synthetic(fsr: FSR, loads: np.ndarray, seed: int) -> np.ndarray:
    return fsr.reading(loads, rng=np.random.default_rng(seed))


def test_calibration_recovers_a_power_law_with_the_preload_subtracted():
    true_k, true_n = 8000.0, 0.8
    fsr = FSR.ideal(law="power", power_k=true_k, power_n=true_n, depth=10.0, noise=0.02)
    loads = np.repeat(np.linspace(0.5, 15.0, 10), 10)  # 100 samples, 2 % noise on R
    R = _synthetic(fsr, loads, seed=1)
    cal = calibrate(loads, R, preload=fsr.preload)
    k, n = cal.params
    # standard errors: n ≈ 0.02/(10·0.6) ≈ 0.003, ln k ≈ 0.003: these bounds are ~4σ
    assert n == pytest.approx(true_n, abs=0.012)
    assert k == pytest.approx(true_k, rel=0.02)
    assert cal.r2 > 0.99 and cal.used == 100 and cal.excluded == 0
    assert cal.rms_relative_error == pytest.approx(0.02 / true_n, rel=0.3)  # noise / n
    assert cal.preload == fsr.preload
    # the calibrated pad reads the applied force (not the total)
    assert float(cal.force(fsr.resistance(5.0))) == pytest.approx(5.0, rel=0.03)
    # without subtracting the preload the fit is biased: the law of the wrong force
    biased = calibrate(loads, R)
    assert abs(biased.params[1] - true_n) > 0.15
    assert biased.rms_relative_error > 3 * cal.rms_relative_error


def test_calibration_from_adc_counts():
    fsr = FSR.ideal(law="power", power_k=7000.0, power_n=0.75, noise=0.01)
    loads = np.repeat([0.0, 0.5, 1.0, 2.0, 4.0, 8.0, 12.0, 16.0], 5)
    ro = Readout(Divider(r_m=3e3), ADC(bits=12))
    counts = ro.counts(_synthetic(fsr, loads, seed=3))
    cal = calibrate(loads, counts, readout=ro)
    assert cal.params[1] == pytest.approx(0.75, abs=0.015)
    assert cal.params[0] == pytest.approx(7000.0, rel=0.03)
    assert cal.excluded == 5 and cal.used == 35  # the 0 N samples read open
    assert cal.force_range == (0.5, 16.0)


def test_calibration_recovers_a_conductance_law():
    g0, s = 2e-5, 1.2e-4  # S, S/N
    loads = np.repeat(np.linspace(1.0, 20.0, 12), 8)
    rng = np.random.default_rng(11)
    R = 1.0 / (g0 + s * (loads + 1.5)) * np.exp(0.01 * rng.standard_normal(loads.size))
    cal = calibrate(loads, R, law="conductance", preload=1.5)
    assert cal.params[1] == pytest.approx(s, rel=0.01)
    assert cal.params[0] == pytest.approx(g0, abs=2e-5)
    assert cal.r2 > 0.999
    np.testing.assert_allclose(
        cal.force(1.0 / (g0 + s * np.array([3.5, 11.5]))), [2, 10], rtol=0.02
    )
    assert cal.to_dict()["params"]["s_siemens_per_newton"] == cal.params[1]


def test_calibration_refuses_degenerate_data():
    R = FSR.ideal().resistance([1.0, 2.0, 4.0])
    with pytest.raises(InputError, match="at least 3 samples"):
        calibrate([1.0, 2.0], R[:2])
    with pytest.raises(InputError, match="one force"):
        calibrate([5.0, 5.0, 5.0, 5.0], [2e3, 2.1e3, 1.9e3, 2e3])
    with pytest.raises(InputError, match=r"force\[1\] = -2 N"):
        calibrate([1.0, -2.0, 4.0], R)
    with pytest.raises(InputError, match="3 samples but reading has 2"):
        calibrate([1.0, 2.0, 4.0], R[:2])
    with pytest.raises(InputError, match="at least 3 samples"):
        calibrate([0.0, 0.0, 0.0, 1.0], [1e7, 1e7, 1e7, 5e3])  # open readings are excluded
    with pytest.raises(InputError, match="do not fall"):
        calibrate([1.0, 2.0, 4.0], R[::-1])
    with pytest.raises(InputError, match="must be > 0"):
        calibrate([1.0, 2.0, 4.0], [1e3, 0.0, 5e2])
    with pytest.raises(InputError, match="law must be"):
        calibrate([1.0, 2.0, 4.0], R, law="linear")
    with pytest.raises(InputError, match="not finite"):
        calibrate([1.0, np.nan, 4.0], R)


# ---- bad configuration --------------------------------------------------------------------


@pytest.mark.parametrize(
    "make, match",
    [
        (lambda: FSR().resistance(-1.0), r"force = -1 N: a force on the pad must be >= 0"),
        (lambda: FSR().resistance([1.0, -0.5]), r"force\[1\] = -0.5 N"),
        (lambda: FSR().reading([2.0, np.nan]), "must be finite"),
        (lambda: Divider(r_m=0.0), "r_m must be > 0"),
        (lambda: Divider(supply=-5.0), "supply must be > 0"),
        (lambda: ADC(bits=0), "an ADC has 1 to 32 bits, got 0"),
        (lambda: ADC(bits=2.5), "bits must be an integer"),
        (lambda: ADC(v_ref=0.0), "v_ref must be > 0"),
        (lambda: ADC().voltage(1024), r"counts must lie in \[0, 1023\]"),
        (lambda: ADC().voltage(1.5), "whole numbers"),
        (lambda: TransimpedanceAmp(v_ref=1.0), "v_ref must be negative"),
        (lambda: FSR(hysteresis=1.0), "hysteresis must be below 1"),
        (lambda: FSR(depth=-3.0), "depth must be >= 0"),
        (lambda: FSR(saturation_force=0.1), "must be above actuation_force"),
        (lambda: FSR(points=((1.0, 1e3), (2.0, 2e3))), "must fall strictly"),
        (lambda: FSR(law="linear"), "law must be"),
        (lambda: FSR(seed=-1), "seed must be >= 0"),
        (lambda: FSR().reading([1.0, 2.0], [1.0, 0.0]), "non-decreasing"),
    ],
)
def test_bad_configuration_is_one_clear_error(make, match):
    with pytest.raises(InputError, match=match) as exc:
        make()
    assert "\n" not in str(exc.value)
