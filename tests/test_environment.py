"""The fluid Environment: ITTC presets, validation, the current schedule (NumPy and compiled),
scenario-file round trip, value semantics and immutability, the model check."""

from __future__ import annotations

import dataclasses
import json
import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import hydroarm
from hydroarm.hydro.environment import (
    _FRESHWATER_ITTC,
    _SEAWATER_ITTC,
    Environment,
    schedule_arrays,
)
from hydroarm.model.model import DragModel
from hydroarm.validation import InputError

SCHEDULE = ([0.0, 1.0, 3.0, 4.0], [0.0, 2.0, 1.0, 1.0])


# ------------------------------------------------------------------ presets
def test_preset_numbers():
    sw = Environment.seawater()
    assert (sw.density, sw.viscosity) == (1026.0, 1.1892e-6)
    sw10 = Environment.seawater(10)
    assert (sw10.density, sw10.viscosity) == (1027.0, 1.3604e-6)
    fw = Environment.freshwater()
    assert (fw.density, fw.viscosity) == (999.1, 1.1386e-6)
    air = Environment.air()
    assert (air.density, air.viscosity) == (1.204, 1.516e-5)
    vac = Environment.vacuum()
    assert (vac.density, vac.viscosity) == (0.0, 0.0)
    assert vac.is_vacuum and not vac.has_fluid and sw.has_fluid and not sw.is_vacuum
    for env in (sw, fw, air, vac):
        assert np.array_equal(env.gravity, [0.0, 0.0, -9.81])
        assert np.array_equal(env.current, [0.0, 0.0, 0.0])
        assert env.current_schedule is None
        assert env.added_mass and env.buoyancy and env.drag and env.munk_moment


@pytest.mark.parametrize(
    "preset, t, rho, nu",
    [
        # ITTC 7.5-02-01-03 (2011) Table 3 (seawater) and Table 1 (fresh water), ρ to 0.1
        ("seawater", 1, 1028.1, 1.7926e-6),
        ("seawater", 20, 1024.8, 1.0508e-6),
        ("seawater", 30, 1021.8, 8.4253e-7),
        ("freshwater", 20, 998.2, 1.0034e-6),
        ("freshwater", 0, 999.8, 1.7920e-6),
        ("freshwater", 30, 995.6, 8.0071e-7),
    ],
)
def test_preset_table_rows(preset, t, rho, nu):
    env = getattr(Environment, preset)(t)
    assert env.density == pytest.approx(rho, abs=1e-9)
    assert env.viscosity == pytest.approx(nu, rel=1e-12)


def test_preset_interpolates_between_degrees():
    env = Environment.seawater(12.5)  # halfway between the 12 and 13 °C rows
    assert env.density == pytest.approx(0.5 * (1026.6 + 1026.4), abs=1e-9)
    assert env.viscosity == pytest.approx(0.5 * (1.2873e-6 + 1.2532e-6), rel=1e-12)
    env = Environment.freshwater(17.25)
    assert env.viscosity == pytest.approx(1.0811e-6 + 0.25 * (1.0542e-6 - 1.0811e-6), rel=1e-12)


@pytest.mark.parametrize(
    "preset, t", [("seawater", 0.5), ("seawater", 31), ("freshwater", -1), ("seawater", math.nan)]
)
def test_preset_outside_table(preset, t):
    with pytest.raises(InputError, match="temperature_c"):
        getattr(Environment, preset)(t)


def test_presets_accept_overrides():
    env = Environment.seawater(current=(0.5, 0, 0), munk_moment=False)
    assert np.array_equal(env.current, [0.5, 0.0, 0.0]) and not env.munk_moment
    assert env.density == 1026.0
    assert Environment.air(density=1.2).density == 1.2
    assert Environment.vacuum(gravity=(0, 0, -9.80665)).gravity[2] == -9.80665
    with pytest.raises(InputError, match="'currents'"):
        Environment.seawater(currents=(1, 0, 0))


def test_ittc_tables_are_smooth_and_match_independent_correlations():
    """Catches a mistyped row: smooth second differences, and agreement with correlations of
    the same data (Sharqawy et al. 2010 seawater viscosity; Tanaka et al. 2001 water density)."""
    for table in (_SEAWATER_ITTC, _FRESHWATER_ITTC):
        t, rho, nu = (np.array(c, dtype=float) for c in zip(*table, strict=True))
        assert np.all(np.diff(t) == 1.0)
        assert np.all(np.abs(np.diff(rho, 2)) <= 0.2)
        assert np.all(np.diff(nu) < 0)
        assert np.all(np.abs(np.diff(nu, 2)) / nu[1:-1] < 2e-3)
    for T, rho, nu in _SEAWATER_ITTC:
        S = 0.03516504
        mu_w = 4.2844e-5 + 1.0 / (0.157 * (T + 64.993) ** 2 - 91.296)
        A = 1.541 + 1.998e-2 * T - 9.52e-5 * T**2
        B = 7.974 - 7.561e-2 * T + 4.724e-4 * T**2
        mu = mu_w * (1 + A * S + B * S**2)
        assert mu / rho == pytest.approx(nu, rel=6e-4), T
    for T, rho, nu in _FRESHWATER_ITTC:
        a1, a2, a3, a4, a5 = -3.983035, 301.797, 522528.9, 69.34881, 999.974950
        rho_ref = a5 * (1 - (T + a1) ** 2 * (T + a2) / (a3 * (T + a4)))
        assert rho == pytest.approx(rho_ref, abs=0.06), T
        mu_w = 4.2844e-5 + 1.0 / (0.157 * (T + 64.993) ** 2 - 91.296)
        assert mu_w / rho_ref == pytest.approx(nu, rel=1e-3), T


# ------------------------------------------------------------------ validation
@pytest.mark.parametrize(
    "kwargs, match",
    [
        (dict(density=-1.0), r"density.*-1\.0"),
        (dict(density=math.inf), "density"),
        (dict(density="1000"), "density"),
        (dict(density=True), "density"),
        (dict(viscosity=-1e-6), r"viscosity.*-1e-06"),
        (dict(gravity=(0, 0, math.nan)), r"gravity.*nan"),
        (dict(gravity=(0, -9.81)), r"gravity.*\(3,\)"),
        (dict(current=(0, 0, "x")), "current"),
        (dict(current_schedule=([0, 1, 1], [1, 2, 3])), r"strictly increasing.*times\[1\]=1"),
        (dict(current_schedule=([1, 0], [1, 2])), "strictly increasing"),
        (dict(current_schedule=([0, 1], [1, 2, 3])), "same length"),
        (dict(current_schedule=([0, math.nan], [1, 2])), "finite"),
        (dict(current_schedule=([], [])), "length >= 1"),
        (dict(current_schedule=[0, 1, 2]), "pair"),
        (dict(drag=1), r"drag.*True or False"),
        (dict(name=3), "name"),
    ],
)
def test_validation_errors_name_field_and_value(kwargs, match):
    with pytest.raises(InputError, match=match):
        Environment(**kwargs)


def test_zero_viscosity_allowed_in_a_fluid():
    env = Environment(density=1000.0, viscosity=0.0)
    assert env.has_fluid and env.viscosity == 0.0


# ------------------------------------------------------------------ current schedule
def scheduled(current=(2.0, 0.0, -1.0)) -> Environment:
    return Environment.seawater(current=current, current_schedule=SCHEDULE)


@pytest.mark.parametrize(
    "t, scale, slope",
    [
        (-5.0, 0.0, 0.0),  # before the first time: held, still
        (0.0, 0.0, 2.0),  # at a breakpoint: right-hand slope
        (0.5, 1.0, 2.0),
        (1.0, 2.0, -0.5),
        (2.0, 1.5, -0.5),
        (2.5, 1.25, -0.5),
        (3.0, 1.0, 0.0),  # the last segment is flat
        (3.5, 1.0, 0.0),
        (4.0, 1.0, 0.0),  # the last time: held beyond
        (100.0, 1.0, 0.0),
    ],
)
def test_schedule_velocity_and_acceleration(t, scale, slope):
    env = scheduled()
    u0 = np.array([2.0, 0.0, -1.0])
    assert np.allclose(env.current_velocity(t), scale * u0, rtol=1e-15, atol=0)
    assert np.allclose(env.current_acceleration(t), slope * u0, rtol=1e-15, atol=0)


def test_schedule_vectorised_matches_scalar():
    env = scheduled()
    ts = np.linspace(-1.0, 5.0, 61)
    U, A = env.current_velocities(ts), env.current_accelerations(ts)
    assert U.shape == A.shape == (61, 3)
    for k, t in enumerate(ts):
        assert np.array_equal(U[k], env.current_velocity(t))
        assert np.array_equal(A[k], env.current_acceleration(t))


def test_array_times_and_has_current():
    env = scheduled()
    ts = np.array([0.5, 2.0])
    assert np.array_equal(env.current_velocity(ts), env.current_velocities(ts))
    assert np.array_equal(env.current_acceleration(ts), env.current_accelerations(ts))
    assert env.current_velocity(np.float64(0.5)).shape == (3,)
    assert env.current_velocity(np.array(0.5)).shape == (3,)
    assert env.has_current
    assert not Environment.seawater().has_current
    assert not env.with_(current_schedule=([0.0, 1.0], [0.0, 0.0])).has_current
    assert Environment.vacuum(current=(0.1, 0, 0)).has_current


def test_constant_and_single_point_schedules():
    env = Environment.seawater(current=(0.3, 0.1, 0.0))
    assert np.array_equal(env.current_velocity(7.0), [0.3, 0.1, 0.0])
    assert np.array_equal(env.current_acceleration(7.0), [0.0, 0.0, 0.0])
    times, scale = schedule_arrays(env)
    assert np.array_equal(times, [0.0]) and np.array_equal(scale, [1.0])
    assert times.dtype == scale.dtype == np.float64
    one = env.with_(current_schedule=([2.0], [0.5]))
    assert np.allclose(one.current_velocities([0.0, 2.0, 9.0]), [[0.15, 0.05, 0.0]] * 3)
    assert np.array_equal(schedule_arrays(one)[1], [0.5])
    with pytest.raises(InputError, match="finite"):
        env.current_velocity(math.nan)


@settings(max_examples=200, deadline=None)
@given(t=st.one_of(st.floats(-2.0, 6.0), st.sampled_from(SCHEDULE[0])))
def test_compiled_current_matches_numpy(t):
    from hydroarm.hydro.flow_nb import flow_at
    from hydroarm.hydro.packing import pack_flow

    for env in (scheduled(), Environment.seawater(current=(0.2, -0.4, 0.1))):
        u, du = np.empty(3), np.empty(3)
        flow_at(0.0, 0.0, 0.0, t, pack_flow(env), u, du)  # the kernels' path
        assert np.allclose(u, env.current_velocity(t), rtol=1e-14, atol=1e-15)
        assert np.allclose(du, env.current_acceleration(t), rtol=1e-14, atol=1e-15)


# ------------------------------------------------------------------ files and copies
def test_to_dict_from_dict_round_trip():
    envs = [
        Environment.seawater(),
        Environment.vacuum(),
        scheduled().with_(munk_moment=False, drag=False, name="test tank"),
        Environment(density=1000, viscosity=1e-6, gravity=(0, 0, -9.8)),
    ]
    for env in envs:
        d = env.to_dict()
        assert json.loads(json.dumps(d)) == d  # plain types only
        back = Environment.from_dict(json.loads(json.dumps(d)))
        assert back == env and hash(back) == hash(env)
    assert "current_schedule" not in envs[0].to_dict()
    assert envs[2].to_dict()["current_schedule"] == {"times": SCHEDULE[0], "scale": SCHEDULE[1]}


def test_from_dict_preset_with_temperature_and_overrides():
    env = Environment.from_dict(
        {"preset": "seawater", "temperature_c": 10, "current": [0.5, 0, 0], "buoyancy": False}
    )
    assert env == Environment.seawater(10, current=(0.5, 0, 0), buoyancy=False)
    assert Environment.from_dict({"preset": "freshwater"}) == Environment.freshwater(15)
    assert Environment.from_dict({"preset": "vacuum"}) == Environment.vacuum()


@pytest.mark.parametrize(
    "d, match",
    [
        ({"densty": 1000.0}, r"scene\.toml: unknown environment key 'densty'"),
        ({"density": "heavy"}, r"scene\.toml: .*'density' must be a number"),
        ({"gravity": [0, -9.81]}, r"'gravity' must be a list of 3 numbers"),
        ({"drag": "yes"}, r"'drag' must be true or false"),
        ({"name": 5}, r"'name' must be a string"),
        ({"preset": "brine"}, r"'preset' must be one of"),
        ({"preset": "air", "temperature_c": 20}, r"'temperature_c' needs preset"),
        ({"preset": "seawater", "temperature_c": "warm"}, r"'temperature_c' must be a number"),
        ({"preset": "seawater", "temperature_c": 40}, r"scene\.toml: seawater temperature_c"),
        ({"current_schedule": {"times": [0, 1], "scales": [1, 2]}}, r"current_schedule\.scales"),
        ({"current_schedule": {"times": [0, 1]}}, r"current_schedule\.scale' is missing"),
        ({"current_schedule": [[0, 1], [1, 2]]}, r"'current_schedule' must be a table"),
        ({"density": -2.0}, r"scene\.toml: Environment\.density"),
        ({"current_schedule": {"times": [1, 0], "scale": [1, 2]}}, r"scene\.toml: .*increasing"),
    ],
)
def test_from_dict_errors_name_key_and_source(d, match):
    with pytest.raises(InputError, match=match):
        Environment.from_dict(d, source="scene.toml")


def test_immutability_and_copies():
    g = np.array([0.0, 0.0, -9.81])
    env = Environment(density=1000.0, viscosity=1e-6, gravity=g, current_schedule=SCHEDULE)
    g[2] = 0.0  # the environment keeps its own copy
    assert env.gravity[2] == -9.81
    with pytest.raises(dataclasses.FrozenInstanceError):
        env.density = 1.0
    for arr in (env.gravity, env.current, *env.current_schedule):
        assert not arr.flags.writeable
        with pytest.raises(ValueError):
            arr[0] = 1.0
    changed = env.with_(density=1025.0, current=(1, 0, 0))
    assert changed.density == 1025.0 and env.density == 1000.0
    assert np.array_equal(changed.current, [1.0, 0.0, 0.0])
    assert changed.current_schedule is not None
    with pytest.raises(InputError, match="density"):
        env.with_(density=-1.0)
    with pytest.raises(InputError, match="'rho'"):
        env.with_(rho=1.0)


def test_equality_and_hash_compare_values():
    a = Environment.seawater(current=(0.5, 0, 0))
    b = Environment.seawater(current=np.array([0.5, 0.0, 0.0]))
    assert a == b and hash(a) == hash(b)
    assert len({a, b, Environment.seawater()}) == 2
    assert a != Environment.seawater(current=(0.6, 0, 0))
    assert a != a.with_(munk_moment=False)
    assert a != a.with_(current_schedule=SCHEDULE)
    assert Environment(current=(-0.0, 0, 0)) == Environment()
    assert hash(Environment(current=(-0.0, 0, 0))) == hash(Environment())
    assert a != "seawater"


def test_repr_is_short():
    r = repr(scheduled().with_(munk_moment=False))
    assert r.startswith("Environment('seawater 15 °C'") and "munk_moment" in r
    assert len(r) < 140
    assert repr(Environment.vacuum()) == "Environment('vacuum', no fluid)"


# ------------------------------------------------------------------ model check
def with_drag(model, drag: DragModel):
    links = tuple(
        dataclasses.replace(
            lk, segments=tuple(dataclasses.replace(s, drag=drag) for s in lk.segments)
        )
        for lk in model.links
    )
    return dataclasses.replace(model, links=links)


def test_check_for_model_names_reynolds_dependent_segments():
    seed = hydroarm.load_model("seed")
    inviscid = Environment(density=1026.0, viscosity=0.0, name="ideal")
    with pytest.raises(InputError) as err:
        inviscid.check_for_model(seed)
    msg = str(err.value)
    first = seed.links[0]
    assert f"link {first.name!r} segment 0 (white)" in msg and "'ideal'" in msg
    assert "viscosity 0" in msg
    # fine: constant C_d, drag switched off, no fluid, or a viscous fluid
    inviscid.check_for_model(with_drag(seed, DragModel(kind="constant", cd=1.1)))
    inviscid.with_(drag=False).check_for_model(seed)
    Environment.vacuum().check_for_model(seed)
    Environment.seawater().check_for_model(seed)
    with pytest.raises(InputError, match=r"\(cheng\)"):
        inviscid.check_for_model(with_drag(seed, DragModel(kind="cheng")))


# ------------------------------------------------------------------ the dataclass
def test_fields_by_position_and_dataclasses_replace():
    env = Environment(1000.0, 1e-6, (0, 0, -9.8))
    assert env == Environment(density=1000.0, viscosity=1e-6, gravity=(0, 0, -9.8))
    assert [f.name for f in dataclasses.fields(Environment)][:3] == [
        "density",
        "viscosity",
        "gravity",
    ]
    swapped = dataclasses.replace(env, drag=False, current=[0.1, 0, 0])
    assert isinstance(swapped, Environment) and not swapped.drag and env.drag
    assert swapped == env.with_(drag=False, current=(0.1, 0.0, 0.0))
    assert not swapped.current.flags.writeable
    with pytest.raises(InputError, match=r"Environment\.density must be a finite number >= 0"):
        dataclasses.replace(env, density=-3.0)
    with pytest.raises(InputError, match="at most 15 fields"):
        Environment(*range(16))
    with pytest.raises(InputError, match=r"Environment: unknown field 'rho'; fields: density"):
        Environment(rho=1000.0)


@pytest.mark.parametrize(
    "kwargs",
    [
        dict(density=-1.0),
        dict(viscosity="thin"),
        dict(gravity=(0, 0)),
        dict(current={"x": 1}),
        dict(current_schedule=([0, 1], [1])),
        dict(buoyancy=None),
        dict(name=b"bytes"),
        dict(surface_z=math.inf),
        dict(surface_z=0.0, depth=0.0),
        dict(current_profile=3),
        dict(waves="calm"),
        dict(wave_stretching=None),
        dict(density=1000.0, viscosity=1e-6, depth=5.0),
        dict(rho=1.0),
    ],
)
def test_every_problem_is_one_input_error_line(kwargs):
    with pytest.raises(InputError) as err:
        Environment(**kwargs)
    msg = str(err.value)
    assert "\n" not in msg and msg.startswith("Environment")
    for internal in ("pydantic", "validation error", "Input should", "Value error"):
        assert internal not in msg


def test_numpy_scalars_are_plain_values():
    env = Environment(
        density=np.float32(1000.0),
        viscosity=np.float64(1e-6),
        drag=np.bool_(False),
        surface_z=np.int64(0),
        depth=np.int32(20),
    )
    assert type(env.density) is float and env.density == 1000.0
    assert env.drag is False and type(env.surface_z) is float and env.depth == 20.0
    assert Environment(density=-0.0).density == 0.0 and math.copysign(1, Environment().density) > 0


def test_pickle_rebuilds_read_only_without_caches():
    import pickle

    from hydroarm.hydro.packing import pack_flow

    env = scheduled().with_(surface_z=0.0, waves=[{"height": 0.5, "period": 4.0}])
    flow = pack_flow(env)
    assert flow is env.packed_flow is pack_flow(env)  # built once, kept on the environment
    back = pickle.loads(pickle.dumps(env))
    assert back == env and hash(back) == hash(env)
    assert "packed_flow" not in vars(back)
    assert not back.current.flags.writeable and not back.current_schedule[0].flags.writeable
    assert np.array_equal(pack_flow(back), flow)


@pytest.mark.parametrize(
    "key, value, match",
    [
        ("viscosity", "thin", r"'viscosity' must be a number, got 'thin'"),
        ("current", [1, 2, 3, 4], r"'current' must be a list of 3 numbers"),
        ("current", "fast", r"'current' must be a list of 3 numbers"),
        ("munk_moment", 1, r"'munk_moment' must be true or false"),
        ("depth", "deep", r"'depth' must be a number \(m\)"),
        ("waves", "calm", r"'waves' must be a list of tables"),
        # the right type with a wrong value: the field's own message
        ("viscosity", -1e-6, r"scene\.toml: Environment\.viscosity must be a finite number >= 0"),
        ("current", [0, 0, math.inf], r"scene\.toml: Environment\.current must be finite"),
        ("wave_stretching", "stretch", r"'wave_stretching' must be one of none, extrapolate"),
    ],
)
def test_from_dict_words_each_wrong_type_as_the_file_type(key, value, match):
    with pytest.raises(InputError, match=match) as err:
        Environment.from_dict({"preset": "seawater", "surface_z": 0.0, key: value}, "scene.toml")
    assert str(err.value).startswith("scene.toml: ") and "\n" not in str(err.value)


def test_wave_stretching_choices_are_the_waves_modes():
    from typing import get_args

    from hydroarm.hydro.waves import STRETCHING

    literal = get_args(Environment.__pydantic_fields__["wave_stretching"].annotation)
    assert literal == STRETCHING
