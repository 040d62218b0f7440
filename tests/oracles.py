"""Pinocchio and MuJoCo as oracles: load an exported URDF and evaluate M(q) and the CoM."""

from __future__ import annotations

import numpy as np


def pinocchio_mass_com(urdf_path, q):
    """(M, total mass, CoM) of a URDF at q by Pinocchio."""
    import pinocchio as pin

    pm = pin.buildModelFromUrdf(str(urdf_path))
    pd = pm.createData()
    M = pin.crba(pm, pd, np.asarray(q, dtype=float))
    M = np.triu(M) + np.triu(M, 1).T
    com = pin.centerOfMass(pm, pd, np.asarray(q, dtype=float))
    return M, float(sum(inert.mass for inert in pm.inertias)), np.array(com)


def mujoco_mass_com(urdf_path, q):
    """(M, total mass, CoM) of a URDF at q by MuJoCo (its own URDF importer)."""
    import mujoco

    mm = mujoco.MjModel.from_xml_path(str(urdf_path))
    md = mujoco.MjData(mm)
    md.qpos[:] = q
    mujoco.mj_forward(mm, md)
    M = np.zeros((mm.nv, mm.nv))
    try:
        mujoco.mj_fullM(mm, md, M)  # mujoco >= 4
    except TypeError:
        mujoco.mj_fullM(mm, M, md.qM)  # mujoco 3.x
    return M, float(mm.body_mass.sum()), np.array(md.subtree_com[0])
