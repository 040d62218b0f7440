"""Public dynamics functions: validation, then the compiled kernels.

Bad input (a shape, a non-finite state, an unknown option) raises InputError before any
computation; a non-finite result computed from finite input raises NumericalError.

Every function takes one state (n,) or a batch (N, n) (time or samples along the first axis),
an environment ``env`` (None: vacuum with standard gravity (0, 0, -9.81) m/s² in the world), a
base motion ``base`` (None: fixed at the world origin; a 4×4 pose; or a BaseMotion) and the
time ``t`` (s; a scalar, or (N,) for a batch) at which the base motion is read.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from hydroarm.base_motion import BaseMotion, FixedBase, as_base_motion
from hydroarm.errors import InputError, NumericalError
from hydroarm.model.model import Model
from hydroarm.validation import as_configuration

STANDARD_GRAVITY = np.array([0.0, 0.0, -9.81])
_PRESETS = ("vacuum", "air", "seawater", "freshwater")


def as_environment(env):
    """None (vacuum, standard gravity), an Environment, or a preset name ("seawater", …)."""
    if env is None:
        return None
    from hydroarm.hydro.environment import Environment

    if isinstance(env, str):
        if env not in _PRESETS:
            raise InputError(f"env must be an Environment or one of {_PRESETS}, got {env!r}")
        return getattr(Environment, env)()
    if not isinstance(env, Environment):
        raise InputError(
            f"env must be None, a hydroarm.Environment or a preset name, got {type(env).__name__}"
        )
    return env


def gravity_of(env) -> np.ndarray:
    """The gravity vector (world, m/s²) of an environment; None is vacuum, standard g."""
    if env is None:
        return STANDARD_GRAVITY
    return np.asarray(env.gravity, dtype=float)


def arm_buffer(model: Model, env) -> np.ndarray:
    """The arm buffer AB (dynamics/arrays.py pack_arm) the compiled plant takes for ``model``
    in ``env``: the rigid inertias, plus the constant added mass M_A when the fluid's added mass
    does not vary with the state (uniform flow); with a free surface, waves or a profile the
    fluid stage adds the wetted added mass per state instead. Built once per (model, env)."""
    from hydroarm.dynamics.arrays import pack_arm
    from hydroarm.hydro.fluid_arrays import constant_added_mass
    from hydroarm.hydro.packing import env_key

    key = "plant.arm." + repr(env_key(env))
    return model.derived(key, lambda mdl: pack_arm(mdl, I_extra=constant_added_mass(mdl, env)))


def fluid_arrays(model: Model, env) -> tuple[np.ndarray, np.ndarray]:
    """What the compiled plant (plant/compiled.py) takes for ``model`` in ``env``: (the arm
    buffer AB of arm_buffer, a fresh fluid buffer FB of hydro/fluid_arrays.pack_fluid: its
    scratch and REMAX are written by the stage, so one per call or thread). ``env`` is None or
    an Environment (see as_environment); with a fluid it is checked against the model once
    (InputError)."""
    from hydroarm.hydro.fluid_arrays import pack_fluid
    from hydroarm.hydro.packing import env_key

    if env is not None and env.density:

        def check(mdl: Model) -> bool:
            env.check_for_model(mdl)
            return True

        model.derived("hydro.checked." + repr(env_key(env)), check)
    return arm_buffer(model, env), pack_fluid(model, env)


def _reynolds_limits(model: Model) -> np.ndarray:
    """(m,) the upper end of each segment's C_d correlation's Reynolds range."""
    from hydroarm.hydro.drag_coefficient import valid_reynolds_range
    from hydroarm.model.model import DRAG_KINDS

    P = model.packed
    lim = [valid_reynolds_range(DRAG_KINDS[int(k)])[1] for k in P.seg_drag_kind]
    return np.array(lim + [np.inf] * (P.seg_link.shape[0] == 0))


def _segment_names(model: Model) -> tuple[str, ...]:
    """Each packed segment as the model file names it: ``links[1] ('upper_arm')
    .hydro.segments[0]``, a payload's ``payload ('gripper').hydro.segments[0]``."""
    names = []
    for i, link in enumerate(model.links):
        names += [
            f"links[{i}] ({link.name!r}).hydro.segments[{s}]" for s, _ in enumerate(link.segments)
        ]
        if i == model.dof - 1 and model.payload is not None:
            p = model.payload
            names += [f"payload ({p.name!r}).hydro.segments[{s}]" for s, _ in enumerate(p.segments)]
    return tuple(names)


def _warn_reynolds(model: Model, FB: np.ndarray, stacklevel: int) -> None:
    """One ReynoldsRangeWarning per segment whose correlation was used above its range, naming
    the link and the segment and giving the largest Re met. ``stacklevel`` as for
    drag_coefficient.warn_reynolds, counted from here: 3 when the public function calls this
    directly, so that the warning names the user's line."""
    from hydroarm.hydro.fluid_arrays import remax

    REMAX = remax(FB)
    limits = model.derived("hydro.re_limits", _reynolds_limits)
    over = np.flatnonzero(limits < REMAX)
    if over.size == 0:
        return
    from hydroarm.hydro.drag_coefficient import warn_reynolds
    from hydroarm.model.model import DRAG_KINDS

    P = model.packed
    names = model.derived("hydro.segment_names", _segment_names)
    for k in over:
        kind = DRAG_KINDS[int(P.seg_drag_kind[k])]
        warn_reynolds(kind, float(REMAX[k]), names[k], stacklevel=stacklevel)


def as_states(
    model: Model, names_values: list[tuple[str, object]]
) -> tuple[list[np.ndarray], bool]:
    """Several state arrays (e.g. ``[("q", q), ("qd", qd)]``), each validated as a batch
    (N, n) (writable C-contiguous floats: the kernels see one array type, so each is compiled
    once whatever the caller passes), and ``single``: whether they were given as one state (n,).
    InputError, naming the array, on a bad shape, a non-finite entry or unequal shapes."""
    out = []
    single = None
    shape = None
    for name, value in names_values:
        arr, s = as_configuration(model, value, name)
        if shape is None:
            shape, single = arr.shape, s
        elif arr.shape != shape or s != single:
            first = names_values[0][0]
            raise InputError(
                f"{name} has shape {np.shape(value)} but {first} has shape "
                f"{np.shape(names_values[0][1])}: give one state (n,) or batches of equal size"
            )
        out.append(np.require(arr, requirements=("C", "W")))
    return out, bool(single)


def sample_times(t, N: int) -> np.ndarray:
    """``t`` as (N,) sample times: a scalar for every sample, or one time per sample."""
    try:
        ts = np.asarray(t, dtype=float)
    except (TypeError, ValueError):
        raise InputError(f"t must be a number of seconds or an array of them, got {t!r}") from None
    if ts.ndim == 0:
        ts = np.full(N, float(ts))
    if ts.shape != (N,):
        raise InputError(f"t must be a scalar or have {N} entries, got shape {np.shape(t)}")
    return ts


def base_array(base: BaseMotion, t, N: int, env) -> np.ndarray:
    """(N, BASE_LEN) base rows (hydroarm.base_row) per sample: the mounting frame's twist and
    acceleration, gravity, the current and its world-frame rate (vehicle coordinates), the
    vehicle's world pose and the time."""
    from hydroarm.base_row import B_A0, B_G, B_PV, B_RV, B_T, B_U, B_UD, B_V0, BASE_LEN

    V0, A0, G, U3, UD = (
        slice(B_V0, B_V0 + 6),
        slice(B_A0, B_A0 + 6),
        slice(B_G, B_G + 3),
        slice(B_U, B_U + 3),
        slice(B_UD, B_UD + 3),
    )
    RV, PV = slice(B_RV, B_RV + 9), slice(B_PV, B_PV + 3)
    gravity = gravity_of(env)
    current = env is not None and env.density > 0 and env.has_current
    out = np.empty((N, BASE_LEN))
    if isinstance(base, FixedBase) and isinstance(t, float | int) and math.isfinite(t):
        Rt = base.pose[:3, :3].T
        out[:, V0] = 0.0
        out[:, A0] = 0.0
        out[:, G] = Rt @ gravity
        if current:
            if env.current_schedule is None:
                out[:, U3] = Rt @ env.current
                out[:, UD] = 0.0
            else:
                out[:, U3] = Rt @ env.current_velocity(t)
                out[:, UD] = Rt @ env.current_acceleration(t)
        else:
            out[:, U3] = 0.0
            out[:, UD] = 0.0
        out[:, RV] = base.pose[:3, :3].ravel()
        out[:, PV] = base.pose[:3, 3]
        out[:, B_T] = float(t)
        return out
    ts = sample_times(t, N)
    if not np.all(np.isfinite(ts)):
        raise InputError("t must be finite")
    if current:
        U = np.broadcast_to(env.current_velocity(ts), (N, 3))
        Ud = np.broadcast_to(env.current_acceleration(ts), (N, 3))
    else:
        U = Ud = np.zeros((N, 3))
    out[:, B_T] = ts
    if not base.moving:
        pose = base.state(0.0).pose
        Rt = pose[:3, :3].T
        out[:, V0] = 0.0
        out[:, A0] = 0.0
        out[:, G] = Rt @ gravity
        out[:, U3] = U @ Rt.T
        out[:, UD] = Ud @ Rt.T
        out[:, RV] = pose[:3, :3].ravel()
        out[:, PV] = pose[:3, 3]
        return out
    for k in range(N):
        st = base.state(float(ts[k]))
        Rt = st.pose[:3, :3].T
        out[k, V0] = st.velocity
        out[k, A0] = st.acceleration
        out[k, G] = Rt @ gravity
        out[k, U3] = Rt @ U[k]
        out[k, UD] = Rt @ Ud[k]
        out[k, RV] = st.pose[:3, :3].ravel()
        out[k, PV] = st.pose[:3, 3]
    return out


def _fext(model: Model, fext, N: int, single: bool) -> tuple[np.ndarray, bool]:
    n = model.dof
    if fext is None:
        return np.zeros((N, n, 6)), False
    f = np.asarray(fext, dtype=float)
    if f.shape == (n, 6):
        f = np.broadcast_to(f, (N, n, 6))
    if f.shape != (N, n, 6):
        raise InputError(
            f"fext must have shape ({n}, 6) or ({N}, {n}, 6) (one wrench [n; f] per link, "
            f"link coordinates), got {np.shape(fext)}"
        )
    if not np.all(np.isfinite(f)):
        raise InputError("fext must be finite")
    return np.require(f, requirements=("C", "W")), True


def _finish(out: np.ndarray, single: bool) -> np.ndarray:
    """``out`` (N, ...) as returned: its first sample if the input was one state; a
    non-finite entry (the inputs were finite) is a NumericalError."""
    if not math.isfinite(out.sum()) and not np.isfinite(out).all():
        k = int(np.argwhere(~np.isfinite(out))[0][0])
        where = "" if single else f" at sample {k}"
        raise NumericalError(
            f"the dynamics produced a non-finite result{where} (check the model and state)"
        )
    return out[0] if single else out


_PREPARED: list = []


def _prepared(model: Model, env, base):
    """handle.prepared (the Dynamics handle kept per model), imported on first use: the handle
    module builds on this one."""
    if not _PREPARED:
        from hydroarm.plant.handle import prepared

        _PREPARED.append(prepared)
    return _PREPARED[0](model, env, base)


def inverse_dynamics(
    model: Model,
    q,
    qd,
    qdd,
    env=None,
    base=None,
    t=0.0,
    method: str = "rnea",
    friction: bool = True,
    fext=None,
) -> np.ndarray:
    """Joint torques τ (n,) or (N, n) (N·m; N for prismatic joints) for the motion q, q̇, q̈.

    ``env``: None (vacuum), an Environment or a preset name; with a fluid, τ includes added
    mass, buoyancy, drag and the current (hydro/stage_nb.py). ``method``: "rnea" (compiled
    recursive Newton-Euler) or "lagrange" (the paper's formulation: fixed base, no fluid, no
    ``fext``). ``friction``: include the joints' viscous and Coulomb friction. ``fext``:
    external wrenches on the links (n, 6) or (N, n, 6), [n; f] in link coordinates about each
    link's origin.
    """
    if method == "rnea":
        return _prepared(model, env, base)._inverse(q, qd, qdd, t, friction, fext, 4)
    (Q, QD, QDD), single = as_states(model, [("q", q), ("qd", qd), ("qdd", qdd)])
    env = as_environment(env)
    bm = as_base_motion(base)
    if method == "lagrange":
        if bm.moving or fext is not None or (env is not None and env.density):
            raise InputError("method='lagrange' supports a fixed base, no fluid and no fext only")
        from hydroarm.dynamics.lagrange import inverse_dynamics_lagrange

        g_vehicle = bm.state(0.0).pose[:3, :3].T @ gravity_of(env)
        tau = np.atleast_2d(inverse_dynamics_lagrange(model, Q, QD, QDD, gravity=g_vehicle))
        tau = tau + QDD * model.packed.armature
        if friction:
            tau = tau + joint_friction(model, QD)
        return _finish(tau, single)
    raise InputError(f"method must be 'rnea' or 'lagrange', got {method!r}")


def joint_friction(model: Model, qd: np.ndarray) -> np.ndarray:
    """Joint friction torques b q̇ + F_c tanh(q̇/ε), same shape as ``qd``."""
    P = model.packed
    return P.viscous * qd + P.coulomb * np.tanh(qd / P.epsilon)


def _wet_added_mass(model: Model, env, AB, FB, Q, base, t) -> np.ndarray:
    """(N, n, 6, 6) the links' wetted added mass per sample (field mode: free surface)."""
    from hydroarm.plant.compiled import wet_added_mass_batch

    N, n = Q.shape
    B = base_array(as_base_motion(base), t, N, env)
    DM = np.zeros((N, n, 6, 6))
    wet_added_mass_batch(AB, FB, Q, B, DM)
    return DM


def mass_matrix(model: Model, q, env=None, base=None, t=0.0) -> np.ndarray:
    """Joint-space mass matrix M(q) (n, n) or (N, n, n), armature included (CRBA); in a
    fluid M_RB + M_A, the added mass of the links' strips (with a free surface: of their
    wetted parts, for the base pose at ``t``)."""
    return _prepared(model, env, base).mass_matrix(q, t)


def forward_dynamics(
    model: Model, q, qd, tau, env=None, base=None, t=0.0, friction: bool = True, fext=None
) -> np.ndarray:
    """Joint accelerations q̈ (n,) or (N, n) under torques τ (ABA), in ``env``."""
    return _prepared(model, env, base)._forward(q, qd, tau, t, friction, fext, 4)


def static_environment(env):
    """``env`` with still water and no drag: what gravity_torque sees (weight and buoyancy;
    with a free surface, the still surface at surface_z)."""
    env = as_environment(env)
    if env is None or not env.density:
        return env
    return env.with_(
        current=(0.0, 0.0, 0.0), current_schedule=None, drag=False, waves=(), current_profile=None
    )


def gravity_torque(model: Model, q, env=None, base=None, t=0.0) -> np.ndarray:
    """Torques that hold the arm still against gravity and, in a fluid, buoyancy: G(q) (n,)
    or (N, n). The base motion's pose at ``t`` sets the direction of gravity (and, with a free
    surface, how deep the arm is)."""
    return _prepared(model, env, base).gravity(q, t)


def coriolis_matrix(model: Model, q, qd, env=None, base=None, t=0.0) -> np.ndarray:
    """Coriolis matrix C(q, q̇) (n, n) or (N, n, n), with Ṁ - 2C skew-symmetric: the
    Christoffel matrix of mass_matrix(model, q, env). In a fluid it holds the added mass's
    still-water velocity terms (v ×* M_A v); the current's terms are in inverse_dynamics.
    With a free surface the wetted added mass at q is used as if constant (quasi-static)."""
    from hydroarm.dynamics.coriolis import coriolis_matrix_rigid
    from hydroarm.hydro.fluid_arrays import constant_added_mass

    env = as_environment(env)
    if env is None or not env.density or not env.added_mass:
        return coriolis_matrix_rigid(model, q, qd)
    AB, FB = fluid_arrays(model, env)
    MA = constant_added_mass(model, env)
    if MA is not None:
        return coriolis_matrix_rigid(model, q, qd, model.packed.I_spatial + MA)
    (Q, QD), single = as_states(model, [("q", q), ("qd", qd)])
    DM = _wet_added_mass(model, env, AB, FB, Q, base, t)
    C = np.array(
        [
            coriolis_matrix_rigid(model, Q[k], QD[k], model.packed.I_spatial + DM[k])
            for k in range(Q.shape[0])
        ]
    )
    return C[0] if single else C


@dataclass(frozen=True)
class InverseDynamicsDetails:
    """Everything inverse dynamics computes along the way, for one state or a batch
    (leading axis N when batched).

    - ``tau`` (n,): joint torques (N·m / N), friction included if asked;
    - ``joint_wrench`` (n, 6): the wrench [n; f] that link i's parent λ(i) (the vehicle for a
      root link) exerts on link i through joint i, in link i's coordinates about its origin;
    - ``joint_wrench_world`` (n, 6): the same in world axes, about the joint-i frame's origin;
    - ``link_velocity``, ``link_acceleration`` (n, 6): spatial, link coordinates;
    - ``com_position``, ``com_velocity``, ``com_acceleration`` (n, 3): each link's centre of
      mass in the world frame (m, m/s, m/s², classical acceleration);
    - ``base_wrench`` (6,): the wrench [n; f] the arm exerts on the vehicle (through every
      root link), in vehicle coordinates about the vehicle origin; ``base_wrench_world``
      (6,): world axes, same point.
    """

    tau: np.ndarray
    joint_wrench: np.ndarray
    joint_wrench_world: np.ndarray
    link_velocity: np.ndarray
    link_acceleration: np.ndarray
    com_position: np.ndarray
    com_velocity: np.ndarray
    com_acceleration: np.ndarray
    base_wrench: np.ndarray
    base_wrench_world: np.ndarray


def inverse_dynamics_details(
    model: Model,
    q,
    qd,
    qdd,
    env=None,
    base=None,
    t=0.0,
    method="rnea",
    friction=True,
    fext=None,
) -> InverseDynamicsDetails:
    """Inverse dynamics with the joint wrenches, link motion, CoM kinematics in the world and
    the base reaction wrench; see InverseDynamicsDetails. ``method`` must be "rnea"."""
    if method != "rnea":
        raise InputError("inverse_dynamics_details computes with method='rnea' only")
    (Q, QD, QDD), single = as_states(model, [("q", q), ("qd", qd), ("qdd", qdd)])
    N, n = Q.shape
    bm = as_base_motion(base)
    env = as_environment(env)
    B = base_array(bm, t, N, env)
    F, use = _fext(model, fext, N, single)
    ts = sample_times(t, N)
    from hydroarm.plant.compiled import rnea_details_batch

    AB, FB = fluid_arrays(model, env)
    P = model.packed
    tau = np.empty((N, n))
    W = np.empty((N, n, 6))
    Rs = np.empty((N, n, 3, 3))
    ps = np.empty((N, n, 3))
    V = np.empty((N, n, 6))
    A = np.empty((N, n, 6))
    rnea_details_batch(AB, FB, Q, QD, QDD, B, F, use, bool(friction), tau, W, Rs, ps, V, A)
    _warn_reynolds(model, FB, 3)
    # world poses of the vehicle at each sample, then of the link frames
    if bm.moving:
        pose = np.array([bm.state(float(tk)).pose for tk in ts])
    else:
        pose = np.broadcast_to(bm.state(0.0).pose, (N, 4, 4))
    Tl = np.zeros((N, n, 4, 4))
    Tl[..., :3, :3], Tl[..., :3, 3], Tl[..., 3, 3] = Rs, ps, 1.0
    T = np.empty((N, n, 4, 4))
    for i, lam in enumerate(model.parent):  # parents come first
        T[:, i] = (pose if lam < 0 else T[:, lam]) @ Tl[:, i]
    Rw = T[..., :3, :3]
    c_link = P.com
    w_l, v_l = V[..., :3], V[..., 3:]
    al_l, a_l = A[..., :3], A[..., 3:]
    vc_l = v_l + np.cross(w_l, c_link)
    ac_l = a_l + np.cross(al_l, c_link) + np.cross(w_l, vc_l)
    out = {
        "tau": tau,
        "joint_wrench": W,
        "link_velocity": V,
        "link_acceleration": A,
        "com_position": np.einsum("tnij,nj->tni", Rw, c_link) + T[..., :3, 3],
        "com_velocity": np.einsum("tnij,tnj->tni", Rw, vc_l),
        "com_acceleration": np.einsum("tnij,tnj->tni", Rw, ac_l),
    }
    # joint wrenches in world axes about the joint frame origin
    Wn, Wf = W[..., :3], W[..., 3:]
    jo_l = -np.einsum("nji,nj->ni", P.B[:, :3, :3], P.B[:, :3, 3])  # joint origin, link coords
    n_j = Wn - np.cross(jo_l, Wf)
    out["joint_wrench_world"] = np.concatenate(
        [np.einsum("tnij,tnj->tni", Rw, n_j), np.einsum("tnij,tnj->tni", Rw, Wf)], axis=-1
    )
    # the vehicle feels minus what it exerts on the root links (link 1 of a chain), each moved
    # to the vehicle origin
    roots = [i for i, lam in enumerate(model.parent) if lam < 0]
    f_v = np.einsum("trij,trj->ti", Rs[:, roots], Wf[:, roots])
    n_v = np.einsum("trij,trj->ti", Rs[:, roots], Wn[:, roots]) + np.cross(
        ps[:, roots], np.einsum("trij,trj->tri", Rs[:, roots], Wf[:, roots])
    ).sum(axis=1)
    bw = -np.concatenate([n_v, f_v], axis=-1)
    out["base_wrench"] = bw
    Rv = pose[:, :3, :3]
    out["base_wrench_world"] = np.concatenate(
        [np.einsum("tij,tj->ti", Rv, bw[:, :3]), np.einsum("tij,tj->ti", Rv, bw[:, 3:])], axis=-1
    )
    arrays = out
    for k, v in arrays.items():
        if not np.all(np.isfinite(v)):
            raise NumericalError(f"the dynamics produced a non-finite {k}")
    if single:
        arrays = {k: v[0] for k, v in arrays.items()}
    return InverseDynamicsDetails(**arrays)
