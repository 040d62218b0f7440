"""URDF export and import: oracles (Pinocchio, MuJoCo), round trips, fallbacks, bad input."""

from __future__ import annotations

import numpy as np
import pytest

import hydroarm
from hydroarm.dynamics.jacobian_mass import center_of_mass, mass_matrix_jacobian
from hydroarm.errors import ModelError
from hydroarm.kinematics import fk, link_poses
from hydroarm.model import build_model
from hydroarm.model.random import random_model, random_model_dict
from hydroarm.model.urdf_export import urdf_string
from hydroarm.model.urdf_import import load_urdf, loads_urdf
from oracles import mujoco_mass_com, pinocchio_mass_com

ARMS = [
    ("seed", None),
    ("dh", dict(n=5, seed=1, convention="dh", prismatic=0.0)),
    ("mdh", dict(n=6, seed=2, convention="mdh", prismatic=0.3)),
    ("origin", dict(n=4, seed=3, convention="origin", prismatic=0.3)),
    ("mixed+payload", dict(n=7, seed=4, convention="mixed", prismatic=0.3, payload=True)),
    ("prismatic-dh", dict(n=3, seed=5, convention="dh", prismatic=1.0)),
]


def _model(spec):
    name, kw = spec
    return hydroarm.load_model("seed") if kw is None else random_model(**kw)


@pytest.fixture(params=ARMS, ids=[a[0] for a in ARMS])
def arm(request, tmp_path):
    model = _model(request.param)
    path = tmp_path / f"{model.name}.urdf"
    hydroarm.export_urdf(model, path)
    return model, path


def _configs(model, k=4, seed=0):
    rng = np.random.default_rng(seed)
    return rng.uniform(-1.5, 1.5, size=(k, model.dof))


@pytest.mark.parametrize("oracle", [pinocchio_mass_com, mujoco_mass_com], ids=["pin", "mujoco"])
def test_exported_urdf_matches_oracle(arm, oracle):
    model, path = arm
    for q in _configs(model):
        M_ref, mass_ref, com_ref = oracle(path, q)
        M = mass_matrix_jacobian(model, q)
        scale = np.abs(M_ref).max()
        assert np.allclose(M, M_ref, rtol=0, atol=1e-12 * max(scale, 1.0)), (M, M_ref)
        assert mass_ref == pytest.approx(model.total_mass, rel=1e-14)
        np.testing.assert_allclose(center_of_mass(model, q), com_ref, atol=1e-12)


def test_seed_mass_matrix_and_joint_zero_against_pinocchio_frames(tmp_path):
    """The URDF's q is the model's q: the tool frame placement agrees with Pinocchio's."""
    import pinocchio as pin

    model = hydroarm.load_model("seed")
    path = tmp_path / "seed.urdf"
    hydroarm.export_urdf(model, path)
    pm = pin.buildModelFromUrdf(str(path))
    pd = pm.createData()
    fid = pm.getFrameId("tool")
    for q in _configs(model, 6, seed=7):
        pin.framesForwardKinematics(pm, pd, q)
        np.testing.assert_allclose(pd.oMf[fid].homogeneous, fk(model, q), atol=1e-14)


def test_round_trip_toml_urdf_model_is_the_same_model(arm):
    model, path = arm
    back = load_urdf(path)
    assert back.dof == model.dof
    assert [lk.name for lk in back.links] == [lk.name for lk in model.links]
    assert back.total_mass == pytest.approx(model.total_mass, rel=1e-14)
    for q in _configs(model, 3, seed=11):
        np.testing.assert_allclose(fk(back, q), fk(model, q), atol=1e-13)
        np.testing.assert_allclose(
            mass_matrix_jacobian(back, q), mass_matrix_jacobian(model, q), atol=1e-13
        )
        # link frames differ (URDF frames sit at the joints), but every point of the hydro
        # geometry lands on the same place in the base frame
        T0, T1 = link_poses(model, q), link_poses(back, q)
        for i in range(model.dof):
            for s0, s1 in zip(model.links[i].segments, back.links[i].segments, strict=True):
                for a, b in ((s0.start, s1.start), (s0.end, s1.end)):
                    pa = T0[i, :3, :3] @ a + T0[i, :3, 3]
                    pb = T1[i, :3, :3] @ b + T1[i, :3, 3]
                    np.testing.assert_allclose(pa, pb, atol=1e-13)
                assert (s1.diameter, s1.ca, s1.ca_axial, s1.method) == (
                    s0.diameter,
                    s0.ca,
                    s0.ca_axial,
                    s0.method,
                )
                assert s1.drag == s0.drag
            assert back.links[i].volume == pytest.approx(model.links[i].volume, rel=1e-14)
    for j0, j1 in zip(model.joints, back.joints, strict=True):
        assert (j1.name, j1.type) == (j0.name, j0.type)
        for key in (
            "lower",
            "upper",
            "velocity_limit",
            "effort_limit",
            "viscous",
            "coulomb",
            "epsilon",
            "rotor_inertia",
            "gear_ratio",
        ):
            assert getattr(j1, key) == pytest.approx(getattr(j0, key), rel=1e-15), key
    if model.payload is not None:
        assert back.payload is not None
        assert back.payload.mass == model.payload.mass
        assert back.payload.volume == pytest.approx(model.payload.volume, rel=1e-14)


def test_export_import_export_is_stable(arm, tmp_path):
    _, path = arm
    once = load_urdf(path)
    again = tmp_path / "again.urdf"
    hydroarm.export_urdf(once, again)
    twice = load_urdf(again)
    # URDF stores rotations as roll-pitch-yaw: rpy -> matrix -> rpy may move the last bit
    assert twice.links == once.links and twice.payload == once.payload
    np.testing.assert_array_equal(twice.tool, once.tool)
    for j1, j2 in zip(once.joints, twice.joints, strict=True):
        np.testing.assert_allclose(j2.A, j1.A, rtol=0, atol=4e-16)
        np.testing.assert_array_equal(j2.B, j1.B)
        np.testing.assert_allclose(j2.params["rpy"], j1.params["rpy"], rtol=0, atol=4e-16)


def test_armature_and_friction_travel(tmp_path):
    model = random_model(4, seed=9, armature=True)
    path = tmp_path / "arm.urdf"
    hydroarm.export_urdf(model, path)
    back = load_urdf(path)
    np.testing.assert_allclose(back.packed.armature, model.packed.armature, rtol=1e-15)
    assert np.all(model.packed.armature > 0)
    q = _configs(model, 1)[0]
    # armature adds to the diagonal only: the same arm without motors
    raw = random_model_dict(4, seed=9, armature=True)
    for lk in raw["links"]:
        del lk["joint"]["motor"]
    M_no = mass_matrix_jacobian(build_model(raw), q)
    np.testing.assert_allclose(
        mass_matrix_jacobian(model, q) - M_no, np.diag(model.packed.armature), atol=1e-12
    )
    text = path.read_text()
    assert 'damping="' in text and 'friction="' in text


def test_import_without_extension_uses_collision_cylinders(tmp_path):
    model = hydroarm.load_model("seed")
    text = urdf_string(model)
    start = text.index("<hydroarm")
    stop = text.index("</hydroarm>") + len("</hydroarm>")
    plain = text[:start] + text[stop:]
    m2 = loads_urdf(plain, "plain.urdf")
    for i in range(3):
        s0, s1 = model.links[i].segments[0], m2.links[i].segments[0]
        assert s1.diameter == pytest.approx(s0.diameter)
        assert s1.length == pytest.approx(s0.length)
        assert (s1.ca, s1.ca_axial, s1.drag.kind) == (1.0, 0.0, "white")
        assert m2.links[i].volume == pytest.approx(model.links[i].volume, rel=1e-12)
    # the tool link is found by its name without the extension too
    q = np.array([0.2, -0.4, 0.9])
    np.testing.assert_allclose(fk(m2, q), fk(model, q), atol=1e-14)


URDF_HEAD = '<?xml version="1.0"?>\n<robot name="r">\n'


def _chain_urdf(body: str) -> str:
    return URDF_HEAD + body + "</robot>\n"


BASIC = """
  <link name="a"/>
  <link name="b"><inertial><mass value="1"/><inertia ixx="0.01" iyy="0.01" izz="0.01"/>
  </inertial></link>
  <joint name="j1" type="revolute"><parent link="a"/><child link="b"/><axis xyz="0 1 0"/>
    <limit lower="-1" upper="1" effort="10" velocity="1"/></joint>
"""


def test_fixed_links_merge_into_moving_link():
    body = (
        BASIC
        + """
  <link name="c"><inertial><origin xyz="0.5 0 0"/><mass value="2"/>
    <inertia ixx="0.02" iyy="0.02" izz="0.02"/></inertial></link>
  <joint name="f" type="fixed"><parent link="b"/><child link="c"/>
    <origin xyz="0 0 0.1"/></joint>
"""
    )
    m = loads_urdf(_chain_urdf(body))
    assert m.dof == 1
    assert m.links[0].mass == pytest.approx(3.0)
    np.testing.assert_allclose(m.links[0].com, [1.0 / 3.0, 0.0, 2 * 0.1 / 3.0], atol=1e-15)


def test_continuous_joint_has_no_position_limits():
    body = BASIC.replace('type="revolute"', 'type="continuous"')
    m = loads_urdf(_chain_urdf(body))
    assert m.joints[0].lower == -np.inf and m.joints[0].upper == np.inf
    assert m.joints[0].effort_limit == 10.0


@pytest.mark.parametrize(
    "text, needle",
    [
        ("<robot", "XML syntax error"),
        ("<model/>", "<model>"),
        (_chain_urdf("<link name='a'/>"), "no moving joint"),
        (_chain_urdf(BASIC.replace('type="revolute"', 'type="floating"')), "floating"),
        (_chain_urdf(BASIC.replace('<child link="b"/>', '<child link="zz"/>')), "'zz'"),
        (_chain_urdf(BASIC + '<link name="x"/>'), "one root link"),
        (
            _chain_urdf(
                BASIC.replace('<axis xyz="0 1 0"/>', '<axis xyz="0 1 0"/><mimic joint="j0"/>')
            ),
            "mimic",
        ),
        (_chain_urdf(BASIC.replace('<mass value="1"/>', '<mass value="-1"/>')), "mass"),
        (_chain_urdf(BASIC.replace('<axis xyz="0 1 0"/>', '<axis xyz="0 1"/>')), "axis"),
        (_chain_urdf(BASIC.replace('ixx="0.01"', 'ixx="1"')), "triangle"),
    ],
)
def test_bad_urdf_gives_one_clear_error(text, needle):
    with pytest.raises(ModelError) as err:
        loads_urdf(text, "bad.urdf")
    msg = str(err.value)
    assert "bad.urdf" in msg
    assert needle in msg
    assert "Traceback" not in msg


def test_xml_entity_bomb_is_refused():
    bomb = (
        '<?xml version="1.0"?>\n<!DOCTYPE lolz [<!ENTITY lol "lol">'
        '<!ENTITY lol2 "&lol;&lol;&lol;&lol;&lol;&lol;&lol;&lol;&lol;&lol;">]>\n'
        "<robot name='r'>&lol2;</robot>"
    )
    with pytest.raises(ModelError, match="unsafe XML"):
        loads_urdf(bomb, "bomb.urdf")


def test_external_entity_is_refused(tmp_path):
    secret = tmp_path / "secret.txt"
    secret.write_text("top secret")
    xxe = (
        f'<?xml version="1.0"?>\n<!DOCTYPE r [<!ENTITY x SYSTEM "file://{secret}">]>\n'
        "<robot name='r'>&x;</robot>"
    )
    with pytest.raises(ModelError, match="unsafe XML"):
        loads_urdf(xxe, "xxe.urdf")


def test_load_model_dispatches_on_urdf_suffix(tmp_path):
    path = tmp_path / "seed.urdf"
    hydroarm.export_urdf("seed", path)
    m = hydroarm.load_model(path)
    assert m.dof == 3 and m.source == str(path)


def test_export_is_atomic_and_leaves_no_temp_files(tmp_path, monkeypatch):
    """A failure between writing and renaming leaves the old file and no temporary file."""
    import hydroarm.fileio as fio

    path = tmp_path / "out.urdf"
    path.write_text("old")

    def failing_replace(src, dst):
        raise OSError("disk full")

    monkeypatch.setattr(fio.os, "replace", failing_replace)
    with pytest.raises(OSError, match="disk full"):
        hydroarm.export_urdf("seed", path)
    assert path.read_text() == "old"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["out.urdf"]
    monkeypatch.undo()
    hydroarm.export_urdf("seed", path)
    assert "<robot" in path.read_text()
