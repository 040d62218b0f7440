"""Forward kinematics: hydroarm against Pinocchio and the Robotics Toolbox, side by side.

Run: ``python benchmarks/bench_kinematics.py`` (needs ``pip install -e '.[bench]'``).
Reports µs per call and ratios (hydroarm / reference) on the seed arm and random standard-DH
chains of 6, 12 and 30 joints; per call and, for a batch of N = 1000 configurations, per sample.
"""

from __future__ import annotations

import numpy as np

import hydroarm
from common import per_call, pinocchio_model, report, rtb_robot
from hydroarm.model.random import random_model

N_BATCH = 1000


def main() -> None:
    import pinocchio as pin

    arms = [hydroarm.load_model("seed")] + [
        random_model(n, seed=n, convention="dh", prismatic=0.0) for n in (6, 12, 30)
    ]
    rows = []
    for arm in arms:
        rng = np.random.default_rng(0)
        q = rng.uniform(-1, 1, arm.dof)
        Q = rng.uniform(-1, 1, (N_BATCH, arm.dof))
        pm, pd = pinocchio_model(arm)
        fid = pm.getFrameId("tool")
        robot = rtb_robot(arm)
        np.testing.assert_allclose(hydroarm.fk(arm, q), robot.fkine(q).A, atol=1e-12)

        def pin_fk(q=q, pm=pm, pd=pd, fid=fid):
            pin.forwardKinematics(pm, pd, q)
            return pin.updateFramePlacement(pm, pd, fid)

        t_h = per_call(lambda arm=arm, q=q: hydroarm.fk(arm, q))
        t_hb = per_call(lambda arm=arm, Q=Q: hydroarm.fk(arm, Q), min_time=0.5) / N_BATCH
        t_pin = per_call(pin_fk)
        t_rtb = per_call(lambda robot=robot, q=q: robot.fkine(q))
        rows.append(
            (
                arm.name,
                arm.dof,
                t_h * 1e6,
                t_hb * 1e6,
                t_pin * 1e6,
                t_rtb * 1e6,
                t_h / t_pin,
                t_hb / t_pin,
                t_h / t_rtb,
                t_hb / t_rtb,
            )
        )
    report(
        "Tool pose fk (µs; ratios = hydroarm / reference)",
        rows,
        (
            "arm",
            "n",
            "hydroarm",
            "hydroarm batch/sample",
            "pin",
            "rtb",
            "÷pin",
            "batch÷pin",
            "÷rtb",
            "batch÷rtb",
        ),
    )


def bench_ik() -> None:
    """IK of the seed arm: hydroarm closed form and numeric against rtb's ikine_LM."""
    from spatialmath import SE3

    arm = hydroarm.load_model("seed")
    robot = rtb_robot(arm)
    q_true = np.array([0.3, -0.7, 0.5])
    p = hydroarm.fk(arm, q_true)[:3, 3]
    mask = [1, 1, 1, 0, 0, 0]  # position only
    Tgoal = SE3(hydroarm.fk(arm, q_true))
    sol = robot.ikine_LM(Tgoal, q0=np.zeros(3), mask=mask)
    assert sol.success
    t_cf = per_call(lambda: hydroarm.ik(arm, p))
    t_nm = per_call(lambda: hydroarm.ik(arm, p, method="numeric", q0=np.zeros(3)))
    t_rtb = per_call(lambda: robot.ikine_LM(Tgoal, q0=np.zeros(3), mask=mask))
    report(
        "IK of the seed arm, tool position (µs per call; ratio = hydroarm / rtb.ikine_LM)",
        [
            ("closed form (all branches)", t_cf * 1e6, t_cf / t_rtb),
            ("numeric LM from q = 0", t_nm * 1e6, t_nm / t_rtb),
            ("rtb ikine_LM from q = 0", t_rtb * 1e6, 1.0),
        ],
        ("solver", "µs", "÷rtb"),
    )


if __name__ == "__main__":
    main()
    bench_ik()
