"""τ split by physical effect: ``hydro_breakdown``.

Each effect is a set of link wrenches f_i (what the joints must supply, link coordinates about
the link origins); its torque is the recursions' backward pass τ_j = S_jᵀ Σ_{i≥j} ʲX_iᵀ f_i,
evaluated here with NumPy from the link poses (fk). The rigid parts come from the compiled rigid
RNEA; the fluid's from the fluid stage's terms (hydro/stage_nb.py, one pass with ``terms`` on:
plant/compiled.py fluid_terms_batch), checked term by term against an independent NumPy fluid
in the tests (tests/fluid_reference.py); the sum of the parts equal to inverse_dynamics' τ is
a check of the composition:

- inertia: I_RB a⁰ (+ armature q̈), a⁰ the link accelerations with q̇ = 0 and v₀ = 0;
- coriolis: the rest of the rigid motion terms, I_RB (a − a⁰) + v ×* I_RB v;
- gravity: −weight; buoyancy: −(ρ V (−g)) at the centre of buoyancy (−T_BUOYANCY);
- added_mass: M_A a (M_A the constant added mass, or with a free surface the wetted one);
- added_mass_coriolis: v_r ×* M_A v_r − M_A (v_c × v_r) (−T_ADDED_MASS_CORIOLIS), which holds
  the Munk moment (Munk couples taken out when the environment's munk_moment is off); at q̇ = 0
  in a steady current it is the current's Munk moment v_c ×* M_A v_c alone
  (docs/hydrodynamics.md, "The Munk moment in a steady current");
- fluid_acceleration: −(M_A + M_FK) a_c (−T_FLUID_ACCELERATION);  drag: −(strip-theory drag)
  (−T_DRAG);  friction. The stage's T_ADDED_MASS_VELOCITY, v ×* M_A v, cancels the augmented
  inertia's velocity product and is in no part (the rigid coriolis uses the rigid inertia).
"""

from __future__ import annotations

from dataclasses import dataclass, fields

import numpy as np

from hydroarm.model.model import PRISMATIC, Model

EFFECTS = (
    "inertia",
    "coriolis",
    "gravity",
    "buoyancy",
    "added_mass",
    "added_mass_coriolis",
    "drag",
    "fluid_acceleration",
    "friction",
)

#: the effects as the figures and the terminal name them for people; added_mass_coriolis holds
#: the Munk moment (docs/hydrodynamics.md, "The Munk moment in a steady current")
EFFECT_LABELS = {name: name.replace("_", " ") for name in EFFECTS} | {
    "added_mass_coriolis": "added-mass Coriolis, incl. the Munk moment"
}


@dataclass(frozen=True)
class HydroBreakdown:
    """Joint torques by effect, each (n,) or (N, n) (N·m / N); they sum to ``total``, the
    inverse-dynamics τ. Names in EFFECTS order."""

    inertia: np.ndarray
    coriolis: np.ndarray
    gravity: np.ndarray
    buoyancy: np.ndarray
    added_mass: np.ndarray
    added_mass_coriolis: np.ndarray
    drag: np.ndarray
    fluid_acceleration: np.ndarray
    friction: np.ndarray
    total: np.ndarray

    def as_dict(self) -> dict[str, np.ndarray]:
        """{effect: τ part} in EFFECTS order, then "total"."""
        return {f.name: getattr(self, f.name) for f in fields(self)}


@dataclass(frozen=True)
class FluidPower:
    """The fluid's power on the arm (W), () or (N,), split for the energy balance
    (docs/simulation.md, "The energy balance"):

    - ``dissipation``: what drag dissipates in the flow relative to the water, Σ −F·w over the
      strips (F the strip's drag, w its velocity relative to the local water); ≥ 0 strip by
      strip, the same in any frame;
    - ``flow``: the power the moving water puts into the arm: drag's share Σ F·u_f (u_f the
      local water velocity), the fluid acceleration's (Froude-Krylov and the added mass of
      the accelerating water), and the added-mass velocity terms' [0; u × ω]ᵀ M_A [0; u] per
      link. Zero in still water;
    - ``munk``: with ``munk_moment`` off, the power of the Munk couples taken out of the
      added-mass velocity terms (what the potential flow would have stored, any sign: the
      switch makes the fluid non-conservative, in still water too); 0 with it on.

    With the breakdown's torques, q̇·(τ_drag + τ_added_mass_coriolis + τ_fluid_acceleration) =
    dissipation − flow − munk on a fixed base; the rest of the fluid's work is stored (the
    fluid kinetic energy ½ q̇ᵀ M_A q̇, the buoyancy's potential)."""

    dissipation: np.ndarray
    flow: np.ndarray
    munk: np.ndarray


def project(model: Model, F: np.ndarray, T: np.ndarray, f: np.ndarray) -> np.ndarray:
    """τ (N, n) of link wrenches f (N, n, 6) (link coordinates, about the link origins) given
    the joint frames F and link poses T (N, n, 4, 4) in the mounting frame:
    τ_j = S_jᵀ Σ_{i in the subtree of j} f_i, all in the mounting frame (S_j from joint j's
    frame)."""
    R, p = T[..., :3, :3], T[..., :3, 3]
    F0 = np.einsum("tnij,tnj->tni", R, f[..., 3:])
    N0 = np.einsum("tnij,tnj->tni", R, f[..., :3]) + np.cross(p, F0)
    Fc, Nc = model.subtree_sums(F0), model.subtree_sums(N0)
    z, o = F[..., :3, 2], F[..., :3, 3]
    rot = np.einsum("tni,tni->tn", z, Nc - np.cross(o, Fc))
    lin = np.einsum("tni,tni->tn", z, Fc)
    return np.where(model.packed.joint_type == PRISMATIC, lin, rot)


def hydro_breakdown(
    model: Model, q, qd, qdd, env, base=None, t=0.0, friction: bool = True
) -> HydroBreakdown:
    """τ (n,) or (N, n) for the motion q, q̇, q̈ in ``env`` on ``base`` at ``t``, split by
    effect (module docstring); the parts sum to ``inverse_dynamics`` with the same arguments."""
    return breakdown_and_power(model, q, qd, qdd, env, base, t, friction)[0]


def breakdown_and_power(
    model: Model, q, qd, qdd, env, base=None, t=0.0, friction: bool = True
) -> tuple[HydroBreakdown, FluidPower]:
    """``hydro_breakdown`` with the same arguments, and the fluid's power split into the drag's
    dissipation in the relative flow and the flow's power on the arm (FluidPower)."""
    from hydroarm.base_motion import as_base_motion
    from hydroarm.base_row import B_G, B_RV, B_UD, B_V0, B_VEC_LEN
    from hydroarm.hydro.fluid_arrays import NPOWER, NTERMS, constant_added_mass
    from hydroarm.hydro.stage_nb import (
        P_DISSIPATION,
        P_FLOW,
        P_MUNK,
        T_ADDED_MASS_CORIOLIS,
        T_BUOYANCY,
        T_DRAG,
        T_FLUID_ACCELERATION,
    )
    from hydroarm.kinematics.fk import chain_frames
    from hydroarm.plant.api import (
        as_environment,
        as_states,
        base_array,
        fluid_arrays,
        inverse_dynamics,
        joint_friction,
    )
    from hydroarm.plant.compiled import fluid_terms_batch, rnea_batch

    (Q, QD, QDD), single = as_states(model, [("q", q), ("qd", qd), ("qdd", qdd)])
    N, n = Q.shape
    env = as_environment(env)
    bm = as_base_motion(base)
    _, FB = fluid_arrays(model, env)
    AB, vacuum = fluid_arrays(model, None)  # the rigid arm, no fluid
    B = base_array(bm, t, N, env)
    fext0 = np.zeros((N, n, 6))
    Z = np.zeros((N, n))
    # rigid parts with the plant's RNEA in vacuum (checked against Pinocchio in the tests)
    still = slice(B_G, B_UD + B_VEC_LEN)  # gravity, current and its rate: zero
    Bi = B.copy()
    Bi[:, B_V0 : B_V0 + 6] = 0.0
    Bi[:, still] = 0.0
    inertia = np.empty((N, n))
    rnea_batch(AB, vacuum, Q, Z, QDD, Bi, fext0, False, False, inertia)
    Bm = B.copy()
    Bm[:, still] = 0.0
    motion = np.empty((N, n))
    rnea_batch(AB, vacuum, Q, QD, QDD, Bm, fext0, False, False, motion)
    Bg = np.zeros_like(B)
    Bg[:, B_G : B_G + B_VEC_LEN] = B[:, B_G : B_G + B_VEC_LEN]
    Bg[:, B_RV:] = B[:, B_RV:]  # the vehicle's pose and the time
    gravity = np.empty((N, n))
    rnea_batch(AB, vacuum, Q, Z, Z, Bg, fext0, False, False, gravity)
    parts = {name: np.zeros((N, n)) for name in EFFECTS}
    parts["inertia"], parts["coriolis"], parts["gravity"] = inertia, motion - inertia, gravity
    if friction:
        parts["friction"] = joint_friction(model, QD)
    dissipation, flow, munk = np.zeros(N), np.zeros(N), np.zeros(N)
    if env is not None and env.density:
        # the fluid stage's terms and powers, one pass (plant/compiled.py fluid_terms_batch)
        FT, FP = np.zeros((N, n, NTERMS, 6)), np.zeros((N, n, NPOWER))
        V, A, DM = np.empty((N, n, 6)), np.empty((N, n, 6)), np.empty((N, n, 6, 6))
        fluid_terms_batch(AB, FB, Q, QD, QDD, B, FT, FP, V, A, DM)
        MA = constant_added_mass(model, env)
        M = DM if MA is None else np.broadcast_to(MA, (N, n, 6, 6))
        Fj, Tall = chain_frames(model, Q)
        parts["buoyancy"] = project(model, Fj, Tall, -FT[:, :, T_BUOYANCY])
        parts["added_mass"] = project(model, Fj, Tall, np.einsum("tnij,tnj->tni", M, A))
        parts["added_mass_coriolis"] = project(model, Fj, Tall, -FT[:, :, T_ADDED_MASS_CORIOLIS])
        parts["fluid_acceleration"] = project(model, Fj, Tall, -FT[:, :, T_FLUID_ACCELERATION])
        parts["drag"] = project(model, Fj, Tall, -FT[:, :, T_DRAG])
        dissipation = FP[:, :, P_DISSIPATION].sum(axis=1)
        flow = FP[:, :, P_FLOW].sum(axis=1)
        munk = FP[:, :, P_MUNK].sum(axis=1)
    total = inverse_dynamics(model, Q, QD, QDD, env=env, base=bm, t=t, friction=friction)
    out = {name: (v[0] if single else v) for name, v in parts.items()}
    power = FluidPower(*(x[0] if single else x for x in (dissipation, flow, munk)))
    return HydroBreakdown(**out, total=total[0] if single else total), power
