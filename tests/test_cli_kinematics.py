"""``hydroarm fk`` and ``hydroarm ik`` on the command line; the number parser."""

from __future__ import annotations

import json
import math

import click
import numpy as np
import pytest
from click.testing import CliRunner

import hydroarm
from hydroarm.cli import cli
from hydroarm.cli.core import parse_number, parse_vector
from hydroarm.kinematics import fk


def run(*args):
    return CliRunner().invoke(cli, list(args), standalone_mode=False)


@pytest.mark.parametrize(
    "text, value",
    [
        ("1.5", 1.5),
        ("-2e-3", -2e-3),
        ("pi", math.pi),
        ("-pi/2", -math.pi / 2),
        ("2pi/3", 2 * math.pi / 3),
        ("2*pi/3", 2 * math.pi / 3),
        (".5", 0.5),
        ("π/4", math.pi / 4),
    ],
)
def test_parse_number(text, value):
    assert parse_number(text) == pytest.approx(value, rel=1e-15)


@pytest.mark.parametrize("text", ["__import__('os')", "1+2", "pi/0", "nan", "inf", "2**3", ""])
def test_parse_number_refuses_everything_else(text):
    with pytest.raises(click.BadParameter):
        parse_vector(text, "--q")


def test_parse_vector_length_and_degrees():
    np.testing.assert_allclose(
        parse_vector("0 90, -45", "--q", 3, degrees=True), [0, math.pi / 2, -math.pi / 4]
    )
    with pytest.raises(click.BadParameter, match="expected 3 values, got 2"):
        parse_vector("1,2", "--q", 3)


def test_fk_json_matches_library():
    r = run("fk", "seed", "--q", "0.3,-0.7,0.5", "--json")
    assert r.exit_code == 0, r.output
    doc = json.loads(r.output)
    T = fk(hydroarm.load_model("seed"), [0.3, -0.7, 0.5])
    np.testing.assert_allclose(doc["tool"]["matrix"], T, atol=1e-15)
    assert [lk["name"] for lk in doc["links"]] == ["turret", "upper_arm", "forearm"]
    np.testing.assert_allclose(doc["links"][0]["com_m"], [0.0, 0.0, 0.05], atol=1e-15)


def test_fk_degrees_and_text():
    r = run("fk", "seed", "--q", "0 -90 0", "--deg")
    assert r.exit_code == 0, r.output
    assert "(0, 0, -0.65)" in r.output  # the arm hangs straight down


def test_fk_bad_q_is_one_line_error(capfd):
    code = cli.main(["fk", "seed", "--q", "0,1"], standalone_mode=False)
    err = capfd.readouterr().err
    assert code == 1
    assert err == "hydroarm: error: --q has 2 values but model 'seed' has 3 joints\n"
    code = cli.main(["fk", "seed", "--q", "0,x,1"], standalone_mode=False)
    assert code == 2 and "'x' is not a number" in capfd.readouterr().err


def test_ik_lists_all_four_branches_json():
    r = run("ik", "seed", "--target", "0.1", "0.05", "0.75", "--json")
    assert r.exit_code == 0, r.output
    doc = json.loads(r.output)
    branches = {s["branch"] for s in doc["solutions"]}
    assert branches == {"front/elbow-up", "front/elbow-down", "back/elbow-up", "back/elbow-down"}
    arm = hydroarm.load_model("seed")
    for s in doc["solutions"]:
        assert s["success"] is True
        np.testing.assert_allclose(fk(arm, s["q"])[:3, 3], [0.1, 0.05, 0.75], atol=1e-12)


def test_ik_negative_coordinates_and_pose_in_degrees():
    arm = hydroarm.load_model("seed")
    q = np.array([0.4, -0.9, 1.1])
    T = fk(arm, q)
    from hydroarm.spatial import matrix_to_rpy

    rpy = np.rad2deg(matrix_to_rpy(T[:3, :3]))
    nums = [str(float(x)) for x in (*T[:3, 3], *rpy)]
    args = ["ik", "seed", "--target", *nums[:3], "--rpy", *nums[3:], "--deg"]
    r = run(*args, "--json")
    assert r.exit_code == 0, r.output
    sols = json.loads(r.output)["solutions"]
    assert any(np.allclose(s["q"], q, atol=1e-9) for s in sols)


def test_ik_unreachable_is_one_line_with_the_distance(capfd):
    code = cli.main(["ik", "seed", "--target", "2", "0", "0"], standalone_mode=False)
    err = capfd.readouterr().err
    assert code == 1
    assert err.count("\n") == 1 and "1.2525 m beyond the reach of 0.75 m" in err
