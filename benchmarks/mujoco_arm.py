"""A hydroarm model as a MuJoCo MJCF string, for the side-by-side benchmarks.

Body i's frame is joint i's frame (hinge/slide about its z axis at its origin); relative to the
previous body it sits at B_{i-1} A_i (T_base A_1 for the first), so MuJoCo's joint motion is
hydroarm's J(q). Inertials and cylinder geoms are moved from the link frame by B_i. Geoms carry
MuJoCo's ellipsoid fluid model (``fluidshape="ellipsoid"``, optionally with ``fluidcoef``), or
none (``fluidshape="none"``: MuJoCo then applies its inertia-box model to each body); the option
sets the fluid's density and dynamic viscosity. Joint damping is the model's viscous friction
(MuJoCo has no smooth Coulomb term). Gravity compensation (PD + G) is MuJoCo's ``gravcomp``.
"""

from __future__ import annotations

import numpy as np

from hydroarm.model.model import PRISMATIC


def _quat(R: np.ndarray) -> str:
    from scipy.spatial.transform import Rotation

    x, y, z, w = Rotation.from_matrix(R).as_quat()
    return f"{w:.17g} {x:.17g} {y:.17g} {z:.17g}"


def _vec(v) -> str:
    return " ".join(f"{float(x):.17g}" for x in v)


def mjcf(
    model,
    density: float = 1026.0,
    viscosity: float = 1.22e-3,
    dt: float = 1e-3,
    gravcomp: bool = True,
    integrator: str = "RK4",
    *,
    fluidshape: str = "ellipsoid",
    fluidcoef=None,
) -> str:
    """The MJCF text of ``model`` (hydroarm Model) in a fluid (kg/m³, Pa·s). ``fluidshape``:
    "ellipsoid" or "none" (inertia-box model); ``fluidcoef``: the ellipsoid model's five
    coefficients (blunt drag, slender drag, angular drag, Kutta lift, Magnus lift), None for
    MuJoCo's defaults."""
    if fluidshape not in ("ellipsoid", "none"):
        raise ValueError(f"fluidshape must be 'ellipsoid' or 'none', got {fluidshape!r}")
    fluid = ""
    if fluidshape == "ellipsoid":
        fluid = ' fluidshape="ellipsoid"'
        if fluidcoef is not None:
            fluid += f' fluidcoef="{_vec(fluidcoef)}"'
    P = model.packed
    parts = [
        f'<mujoco model="{model.name}">',
        f'<option timestep="{dt}" integrator="{integrator}" gravity="0 0 -9.81" '
        f'density="{density}" viscosity="{viscosity}"/>',
        "<worldbody>",
    ]
    prev_B = P.T_base
    closers = []
    for i in range(P.n):
        X = prev_B @ P.A[i]
        B = P.B[i]
        gc = ' gravcomp="1"' if gravcomp else ""
        parts.append(f'<body name="b{i}" pos="{_vec(X[:3, 3])}" quat="{_quat(X[:3, :3])}"{gc}>')
        jt = "slide" if P.joint_type[i] == PRISMATIC else "hinge"
        parts.append(
            f'<joint name="j{i}" type="{jt}" axis="0 0 1" damping="{P.viscous[i]:.17g}" '
            f'armature="{P.armature[i]:.17g}"/>'
        )
        c = B[:3, :3] @ P.com[i] + B[:3, 3]
        Ic = B[:3, :3] @ P.inertia_com[i] @ B[:3, :3].T
        Ic = 0.5 * (Ic + Ic.T)
        full = [Ic[0, 0], Ic[1, 1], Ic[2, 2], Ic[0, 1], Ic[0, 2], Ic[1, 2]]
        parts.append(
            f'<inertial pos="{_vec(c)}" mass="{max(P.mass[i], 1e-9):.17g}" '
            f'fullinertia="{_vec(np.maximum(full, [1e-9, 1e-9, 1e-9, -1e9, -1e9, -1e9]))}"/>'
        )
        for k in np.flatnonzero(P.seg_link == i):
            a = B[:3, :3] @ P.seg_start[k] + B[:3, 3]
            b = B[:3, :3] @ P.seg_end[k] + B[:3, 3]
            parts.append(
                f'<geom type="cylinder" fromto="{_vec(a)} {_vec(b)}" '
                f'size="{0.5 * P.seg_diameter[k]:.17g}" mass="0" contype="0" conaffinity="0"'
                f"{fluid}/>"
            )
        closers.append("</body>")
        prev_B = B
    parts += closers[::-1]
    parts += ["</worldbody>", "</mujoco>"]
    return "\n".join(parts)
