"""Kinematic trees (issue 18 item 2, first part): a model file's ``parent`` key, the tree in the
packed model and the kernels, FK, the mass matrix, RNEA and ABA against Pinocchio built from
the exported URDF (joints matched by name), and the errors for what stays chains-only."""

from __future__ import annotations

import json

import numpy as np
import pinocchio as pin
import pytest

import hydroarm
from hydroarm.dynamics.lagrange import inverse_dynamics_lagrange
from hydroarm.errors import InputError, ModelError
from hydroarm.kinematics import joint_frames
from hydroarm.model.build import build_model


def _link(name, parent, xyz, rpy=(0.0, 0.0, 0.0), axis=(0.0, 0.0, 1.0), mass=1.0, L=0.3):
    """A link of length L along its x axis on a revolute joint placed by ``origin``."""
    return {
        "name": name,
        "parent": parent,
        "mass": mass,
        "com": [L / 2, 0.01, -0.02],
        "inertia": {"ixx": 0.002, "iyy": mass * L**2 / 12, "izz": mass * L**2 / 12 + 0.001,
                    "ixy": 0.0003},
        "joint": {"name": f"j_{name}", "type": "revolute",
                  "origin": {"xyz": list(xyz), "rpy": list(rpy)}, "axis": list(axis)},
        "hydro": {"segments": [{"start": [0, 0, 0], "end": [L, 0, 0], "diameter": 0.06,
                                "drag": {"model": "constant", "cd": 1.1}}]},
    }  # fmt: skip


def branched_spec() -> dict:
    """A body on a yaw joint carrying two 3-joint arms (left, right) and a 2-joint tail."""
    links = [_link("body", None, (0, 0, 0.1), mass=3.0, L=0.4)]
    for side, y in (("left", 0.15), ("right", -0.15)):
        links += [
            _link(f"{side}1", "body", (0.3, y, 0.0), rpy=(1.2 * np.sign(y), 0.0, 0.0)),
            _link(f"{side}2", f"{side}1", (0.3, 0.0, 0.0), axis=(0.0, 1.0, 0.0)),
            _link(f"{side}3", f"{side}2", (0.3, 0.0, 0.0), axis=(1.0, 0.0, 0.0), L=0.2),
        ]
    links += [
        _link("tail1", "body", (-0.1, 0.0, 0.0), rpy=(0.0, 0.0, np.pi), axis=(0.0, 1.0, 0.0)),
        _link("tail2", "tail1", (0.3, 0.0, 0.0), L=0.2),
    ]
    return {"name": "branched", "links": links}


@pytest.fixture(scope="module")
def tree(tmp_path_factory):
    model = build_model(branched_spec(), "test:branched")
    path = tmp_path_factory.mktemp("tree") / "branched.urdf"
    hydroarm.export_urdf(model, path)
    pm = pin.buildModelFromUrdf(str(path))
    return model, pm


def _pin_index(model, pm):
    """Pinocchio's velocity index of each of our joints, matched by name."""
    return np.array([pm.joints[pm.getJointId(j.name)].idx_v for j in model.joints])


def _pin_q(model, pm, q):
    """Pinocchio's configuration for our q: a continuous joint (nq 2) holds (cos q, sin q)."""
    qp = pin.neutral(pm)
    for j, qi in zip(model.joints, q, strict=True):
        jm = pm.joints[pm.getJointId(j.name)]
        qp[jm.idx_q : jm.idx_q + jm.nq] = [np.cos(qi), np.sin(qi)] if jm.nq == 2 else [qi]
    return qp


def _assert_dynamics_match_pinocchio(model, pm, q, qd, qdd, atol=1e-9):
    """M, RNEA and ABA of ``model`` at (q, q̇, q̈) equal Pinocchio's (joints matched by name;
    vacuum with standard gravity, no joint friction) to ``atol``."""
    pd = pm.createData()
    idx = _pin_index(model, pm)
    qp, vp, ap = _pin_q(model, pm, q), np.zeros(pm.nv), np.zeros(pm.nv)
    vp[idx], ap[idx] = qd, qdd
    M = pin.crba(pm, pd, qp)
    M = np.triu(M) + np.triu(M, 1).T
    np.testing.assert_allclose(hydroarm.mass_matrix(model, q), M[np.ix_(idx, idx)], rtol=0,
                               atol=atol)  # fmt: skip
    tau = pin.rnea(pm, pd, qp, vp, ap)[idx]
    np.testing.assert_allclose(
        hydroarm.inverse_dynamics(model, q, qd, qdd, friction=False), tau, rtol=0, atol=atol
    )
    taup = np.zeros(pm.nv)
    taup[idx] = tau
    np.testing.assert_allclose(
        hydroarm.forward_dynamics(model, q, qd, tau, friction=False),
        pin.aba(pm, pd, qp, vp, taup)[idx],
        rtol=0,
        atol=atol,
    )


def test_parent_key_builds_the_tree():
    model = build_model(branched_spec(), "test:branched")
    assert model.parent == (-1, 0, 1, 2, 0, 4, 5, 0, 7)
    assert not model.is_chain and model.packed.parent.tolist() == list(model.parent)
    assert model.ancestors(6) == [0, 4, 5, 6]
    assert hydroarm.load_model("seed").is_chain


def test_tree_matches_pinocchio_in_vacuum(tree):
    """FK, M, RNEA and ABA of the branched model equal Pinocchio's (from the exported URDF,
    joints matched by name) to 1e-9."""
    model, pm = tree
    pd = pm.createData()
    idx = _pin_index(model, pm)
    rng = np.random.default_rng(3)
    for _ in range(5):
        q, qd, qdd = rng.uniform(-1.5, 1.5, (3, model.dof))
        _assert_dynamics_match_pinocchio(model, pm, q, qd, qdd)
        # the exported URDF link i is our joint frame i (hydroarm.model.urdf_export)
        qp = _pin_q(model, pm, q)
        pin.framesForwardKinematics(pm, pd, qp)
        F = joint_frames(model, q)
        for i, lk in enumerate(model.links):
            np.testing.assert_allclose(
                F[i], pd.oMf[pm.getFrameId(lk.name)].homogeneous, rtol=0, atol=1e-12
            )
        i = model.link_index("left3")
        origin = np.linalg.inv(model.packed.B[i])[:3, 3]  # joint frame 3's origin, link coords
        J = hydroarm.jacobian(model, q, "left3", point=origin)
        pin.computeJointJacobians(pm, pd, qp)
        Jp = pin.getFrameJacobian(
            pm, pd, pm.getFrameId("left3"), pin.ReferenceFrame.LOCAL_WORLD_ALIGNED
        )
        np.testing.assert_allclose(J[:3], Jp[3:][:, idx], rtol=0, atol=1e-9)  # ω rows
        np.testing.assert_allclose(J[3:], Jp[:3][:, idx], rtol=0, atol=1e-9)  # v rows
        assert not J[:, model.link_index("right1")].any()  # another branch: no column


def test_tree_in_water_rnea_and_aba_agree(tree):
    """With every fluid effect, ABA inverts RNEA on the tree (the fluid stage walks parents)."""
    model, _ = tree
    sea = hydroarm.Environment.seawater(current=(0.3, 0.1, 0.0))
    rng = np.random.default_rng(5)
    q, qd, qdd = rng.uniform(-1.0, 1.0, (3, model.dof))
    tau = hydroarm.inverse_dynamics(model, q, qd, qdd, env=sea)
    np.testing.assert_allclose(
        hydroarm.forward_dynamics(model, q, qd, tau, env=sea), qdd, rtol=0, atol=1e-9
    )
    parts = hydroarm.hydro_breakdown(model, q, qd, qdd, sea)
    total = sum(getattr(parts, k) for k in parts.as_dict() if k != "total")
    np.testing.assert_allclose(total, tau, rtol=0, atol=1e-9)


def test_bad_parents_are_named():
    spec = branched_spec()
    spec["links"][1]["parent"] = "left3"
    with pytest.raises(ModelError, match=r"links\[1\] \('left1'\)\.parent: 'left3' is a later"):
        build_model(spec, "test:bad")
    spec = branched_spec()
    dh = {"a": 0.3, "alpha": 0.0, "d": 0.0, "theta": 0.0}
    spec["links"][4]["joint"] = {"name": "j_right1", "type": "revolute", "dh": dh}
    with pytest.raises(ModelError, match=r"links\[4\] \('right1'\)\.joint: a dh joint"):
        build_model(spec, "test:bad-dh")


def test_chains_only_parts_refuse_a_tree(tree):
    model, _ = tree
    z = np.zeros(model.dof)
    with pytest.raises(InputError, match="Lagrange form .* serial chains only; model 'branched'"):
        inverse_dynamics_lagrange(model, z, z, z)


GRIPPER_URDF = """<?xml version="1.0"?>
<robot name="forked">
  <link name="base"/>
  <link name="arm"><inertial><origin xyz="0.2 0 0"/><mass value="2"/>
    <inertia ixx="0.01" iyy="0.05" izz="0.05" ixy="0" ixz="0" iyz="0"/></inertial></link>
  <link name="palm"><inertial><origin xyz="0.02 0 0"/><mass value="0.5"/>
    <inertia ixx="0.001" iyy="0.001" izz="0.001" ixy="0" ixz="0" iyz="0"/></inertial></link>
  <link name="left"><inertial><origin xyz="0.03 0 0"/><mass value="0.1"/>
    <inertia ixx="1e-4" iyy="2e-4" izz="2e-4" ixy="0" ixz="0" iyz="0"/></inertial></link>
  <link name="right"><inertial><origin xyz="0.03 0 0"/><mass value="0.1"/>
    <inertia ixx="1e-4" iyy="2e-4" izz="2e-4" ixy="0" ixz="0" iyz="0"/></inertial></link>
  <joint name="shoulder" type="revolute"><parent link="base"/><child link="arm"/>
    <origin xyz="0 0 0.1" rpy="0 0.3 0"/><axis xyz="0 1 0"/>
    <limit lower="-2" upper="2" effort="10" velocity="2"/></joint>
  <joint name="wrist_mount" type="fixed"><parent link="arm"/><child link="palm"/>
    <origin xyz="0.4 0 0" rpy="0.1 0 0"/></joint>
  <joint name="finger_left" type="prismatic"><parent link="palm"/><child link="left"/>
    <origin xyz="0.05 0.02 0"/><axis xyz="0 1 0"/>
    <limit lower="0" upper="0.04" effort="5" velocity="0.1"/></joint>
  <joint name="finger_right" type="revolute"><parent link="palm"/><child link="right"/>
    <origin xyz="0.05 -0.02 0" rpy="0 0 -0.4"/><axis xyz="0 0 1"/>
    <limit lower="-1" upper="1" effort="5" velocity="1"/></joint>
</robot>
"""


def test_urdf_tree_import_matches_pinocchio(tmp_path):
    """A URDF whose palm (on a fixed joint) carries two fingers imports as a tree (the palm
    merged into the arm, both fingers hanging from it) with Pinocchio's M, RNEA and ABA."""
    path = tmp_path / "forked.urdf"
    path.write_text(GRIPPER_URDF, encoding="utf-8")
    model = hydroarm.load_model(path)
    assert [lk.name for lk in model.links] == ["arm", "left", "right"]
    assert model.parent == (-1, 0, 0)
    pm = pin.buildModelFromUrdf(str(path))
    rng = np.random.default_rng(8)
    for _ in range(5):
        q, qd, qdd = rng.uniform(-0.5, 0.5, (3, model.dof))
        _assert_dynamics_match_pinocchio(model, pm, q, qd, qdd)


def test_tree_survives_the_urdf_round_trip(tree, tmp_path):
    model, _ = tree
    path = tmp_path / "again.urdf"
    hydroarm.export_urdf(model, path)
    again = hydroarm.load_model(path)
    assert again.parent == model.parent
    q = np.random.default_rng(1).uniform(-1, 1, model.dof)
    np.testing.assert_allclose(
        hydroarm.mass_matrix(again, q), hydroarm.mass_matrix(model, q), rtol=0, atol=1e-12
    )


def test_tree_coriolis_matrix_is_pinocchios_and_christoffel(tree):
    """On the tree, C(q, q̇) equals Pinocchio's computeCoriolisMatrix, C q̇ is the
    velocity-product torque RNEA(q, q̇, 0) − G(q), and Ṁ − 2C is skew-symmetric."""
    model, pm = tree
    pd = pm.createData()
    idx = _pin_index(model, pm)
    rng = np.random.default_rng(11)
    q, qd = rng.uniform(-1.0, 1.0, (2, model.dof))
    C = hydroarm.coriolis_matrix(model, q, qd)
    vp = np.empty(pm.nv)
    vp[idx] = qd
    Cp = pin.computeCoriolisMatrix(pm, pd, _pin_q(model, pm, q), vp)
    np.testing.assert_allclose(C, Cp[np.ix_(idx, idx)], rtol=0, atol=1e-9)
    z = np.zeros(model.dof)
    h = hydroarm.inverse_dynamics(model, q, qd, z, friction=False)
    g = hydroarm.inverse_dynamics(model, q, z, z, friction=False)
    np.testing.assert_allclose(C @ qd, h - g, rtol=0, atol=1e-9)
    eps = 1e-6
    Mdot = hydroarm.mass_matrix(model, q + eps * qd) - hydroarm.mass_matrix(model, q - eps * qd)
    Mdot /= 2 * eps
    K = Mdot - 2 * C
    np.testing.assert_allclose(K, -K.T, rtol=0, atol=1e-7)


def test_model_show_draws_the_tree(tree, tmp_path):
    from click.testing import CliRunner

    from hydroarm.cli import cli

    model, _ = tree
    path = tmp_path / "branched.urdf"
    hydroarm.export_urdf(model, path)
    r = CliRunner().invoke(cli, ["model", "show", str(path)])
    assert r.exit_code == 0, r.output
    assert "├── left1  (j_left1)" in r.output and "    └── tail2  (j_tail2)" in r.output
    r = CliRunner().invoke(cli, ["model", "show", str(path), "--json"])
    data = json.loads(r.output)
    assert data["tree"] is True
    assert [lk["parent"] for lk in data["links"]][:3] == ["base", "body", "left1"]
    r = CliRunner().invoke(cli, ["model", "show", "seed", "--json"])
    assert json.loads(r.output)["tree"] is False


def test_tool_and_payload_on_named_links(tmp_path):
    """``tool.link`` and ``payload.link`` fix them to any link: fk is that link's pose times the
    tool placement, the payload's mass is merged into its link (Pinocchio's M from the export
    agrees), and both survive the URDF round trip; an unknown link is named."""
    from hydroarm.kinematics import link_poses

    spec = branched_spec()
    spec["tool"] = {"xyz": [0.2, 0.0, 0.05], "rpy": [0.0, 0.3, 0.0], "link": "left3"}
    spec["payload"] = {"name": "can", "link": "right3", "mass": 0.7, "com": [0.1, 0.0, 0.0]}
    model = build_model(spec, "test:tool-link")
    assert (model.tool_index, model.payload_index) == (3, 6)
    q = np.random.default_rng(2).uniform(-1, 1, model.dof)
    np.testing.assert_allclose(
        hydroarm.fk(model, q), link_poses(model, q)[3] @ model.tool, rtol=0, atol=1e-15
    )
    assert model.packed.mass[6] == pytest.approx(1.7) and model.packed.mass[-1] == 1.0
    path = tmp_path / "tool.urdf"
    hydroarm.export_urdf(model, path)
    pm = pin.buildModelFromUrdf(str(path))
    idx = _pin_index(model, pm)
    M = pin.crba(pm, pm.createData(), _pin_q(model, pm, q))
    M = np.triu(M) + np.triu(M, 1).T
    np.testing.assert_allclose(hydroarm.mass_matrix(model, q), M[np.ix_(idx, idx)], atol=1e-9)
    again = hydroarm.load_model(path)  # the tool's branch now last (the import's order)
    assert again.links[again.tool_index].name == "left3"
    assert again.links[again.payload_index].name == "right3"
    order = [[j.name for j in model.joints].index(j.name) for j in again.joints]
    np.testing.assert_allclose(hydroarm.fk(again, q[order]), hydroarm.fk(model, q), atol=1e-12)
    spec["tool"]["link"] = "fin"
    with pytest.raises(ModelError, match="tool.link: no link named 'fin'"):
        build_model(spec, "test:bad-tool")


@pytest.mark.parametrize("n, seed", [(8, 1), (15, 2), (15, 3)])
def test_random_trees_match_pinocchio(n, seed, tmp_path):
    """Random trees (random parents, mdh and origin joints, a fifth of them prismatic): M,
    RNEA and ABA equal Pinocchio's from the exported URDF to 1e-9."""
    from hydroarm.model.random import random_model

    model = random_model(n, seed=seed, tree=True)
    assert not model.is_chain
    path = tmp_path / "random_tree.urdf"
    hydroarm.export_urdf(model, path)
    pm = pin.buildModelFromUrdf(str(path))
    rng = np.random.default_rng(seed)
    q, qd, qdd = rng.uniform(-0.4, 0.4, (3, n))
    _assert_dynamics_match_pinocchio(model, pm, q, qd, qdd)


FINGERS = """
  <link name="finger_a"><inertial><origin xyz="0.03 0 0"/><mass value="0.08"/>
    <inertia ixx="1e-5" iyy="4e-5" izz="4e-5" ixy="0" ixz="0" iyz="0"/></inertial></link>
  <link name="finger_b"><inertial><origin xyz="0.03 0 0"/><mass value="0.08"/>
    <inertia ixx="1e-5" iyy="4e-5" izz="4e-5" ixy="0" ixz="0" iyz="0"/></inertial></link>
  <joint name="grip_a" type="revolute"><parent link="forearm"/><child link="finger_a"/>
    <origin xyz="0.02 0.015 0" rpy="0 0 0.2"/><axis xyz="0 0 1"/>
    <limit lower="-0.5" upper="0.5" effort="2" velocity="1"/></joint>
  <joint name="grip_b" type="prismatic"><parent link="forearm"/><child link="finger_b"/>
    <origin xyz="0.02 -0.015 0" rpy="0 0 -0.2"/><axis xyz="0 1 0"/>
    <limit lower="-0.02" upper="0.02" effort="2" velocity="0.1"/></joint>
</robot>"""


def test_seed_arm_with_a_two_finger_gripper_matches_pinocchio(tmp_path):
    """The seed arm's URDF with two fingers on the forearm: a tree of five joints, the tool
    kept on the forearm; M, RNEA and ABA equal Pinocchio's in vacuum to 1e-9."""
    seed = tmp_path / "seed.urdf"
    hydroarm.export_urdf("seed", seed)
    path = tmp_path / "seed_gripper.urdf"
    path.write_text(seed.read_text(encoding="utf-8").replace("</robot>", FINGERS))
    model = hydroarm.load_model(path)
    assert model.parent == (-1, 0, 1, 2, 2)
    assert model.links[model.tool_index].name == "forearm"
    arm = hydroarm.load_model("seed")
    q = np.array([0.3, -0.7, 0.5, 0.1, 0.01])
    np.testing.assert_allclose(hydroarm.fk(model, q), hydroarm.fk(arm, q[:3]), atol=1e-12)
    pm = pin.buildModelFromUrdf(str(path))
    rng = np.random.default_rng(4)
    for _ in range(3):
        q, qd, qdd = rng.uniform(-0.4, 0.4, (3, model.dof)) * [1, 1, 1, 1, 0.05]
        _assert_dynamics_match_pinocchio(model, pm, q, qd, qdd)


def test_simulate_runs_on_a_tree(tmp_path):
    """The stepping loop on the gripper tree in seawater: PD + gravity and buoyancy
    compensation from an offset start settles on the held pose, and the held torque there is
    the tree's G(q) in seawater (gravity_torque)."""
    from hydroarm.sim.simulate import simulate

    seed = tmp_path / "seed.urdf"
    hydroarm.export_urdf("seed", seed)
    path = tmp_path / "seed_gripper.urdf"
    path.write_text(seed.read_text(encoding="utf-8").replace("</robot>", FINGERS))
    hold = [0.5, -1.0, 0.3, 0.1, 0.01]
    sc = hydroarm.load_scenario(
        "seed",
        [f"model={str(path)!r}", f"trajectory={{type='hold', q={hold}}}",
         "controller.kp=[50,150,80,5,50]", "controller.kd=[4,20,10,0.2,2]", "duration=3",
         "initial.q=[0.6,-0.9,0.4,0.0,0.0]"],
    )  # fmt: skip
    r = simulate(sc)
    assert r.complete and r.n == 5
    np.testing.assert_allclose(r.q[-1], hold, rtol=0, atol=1e-5)
    G = hydroarm.gravity_torque(sc.model, r.q[-1], env=sc.environment)
    np.testing.assert_allclose(r.tau[-1], G, rtol=0, atol=1e-3)


def test_details_on_a_tree(tree):
    """inverse_dynamics_details on trees (one root; two roots, the tail on the base): each
    link's CoM where FK puts it, and at rest in vacuum the vehicle carries the whole tree's
    weight through its root links, f = m g and n = c × m g about its origin (c the CoM)."""
    from hydroarm.kinematics import com_positions

    spec = branched_spec()
    spec["links"][7]["parent"] = "base"
    two_roots = build_model(spec, "test:two-roots")
    assert [i for i, p in enumerate(two_roots.parent) if p < 0] == [0, 7]
    for model in (tree[0], two_roots):
        q = np.random.default_rng(6).uniform(-1, 1, model.dof)
        z = np.zeros(model.dof)
        d = hydroarm.inverse_dynamics_details(model, q, z, z, friction=False)
        c = com_positions(model, q)
        np.testing.assert_allclose(d.com_position, c, rtol=0, atol=1e-12)
        m = model.packed.mass
        weight = m.sum() * np.array([0.0, 0.0, -9.81])
        c_all = (m[:, None] * c).sum(axis=0) / m.sum()
        np.testing.assert_allclose(d.base_wrench[3:], weight, rtol=0, atol=1e-9)
        np.testing.assert_allclose(d.base_wrench[:3], np.cross(c_all, weight), rtol=0, atol=1e-9)
