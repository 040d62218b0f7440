"""Motion of the arm's base (the vehicle), prescribed as a function of time.

A BaseMotion gives, at time t, the pose of the vehicle frame in the world (4×4, world ← vehicle)
and its spatial velocity and spatial acceleration in vehicle coordinates, angular first:

    v_b = [Rᵀ ω; Rᵀ ṗ],   a_b = d/dt v_b = [Rᵀ ω̇; Rᵀ (p̈ - ω × ṗ)]

with ω, ω̇ the angular velocity and acceleration and p, ṗ, p̈ the position, velocity and
(classical) acceleration of the vehicle origin, all in world coordinates. a_b is Featherstone's
spatial acceleration, which the recursions propagate. The model's ``base`` transform places
the arm (DH frame 0) on the vehicle.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from hydroarm.spatial import rot_axis, transform
from hydroarm.validation import InputError


@dataclass(frozen=True)
class BaseState:
    """The vehicle at one instant: ``pose`` (4, 4) world ← vehicle; ``velocity`` (6,) and
    ``acceleration`` (6,) spatial, vehicle coordinates, [angular; linear]."""

    pose: np.ndarray
    velocity: np.ndarray
    acceleration: np.ndarray

    @property
    def moving(self) -> bool:
        """Whether the base has any velocity or acceleration."""
        return bool(np.any(self.velocity) or np.any(self.acceleration))


def _vec3(x, name: str) -> np.ndarray:
    try:
        v = np.asarray(x, dtype=float).reshape(3)
    except (TypeError, ValueError):
        raise InputError(f"{name} must be 3 numbers, got {x!r}") from None
    if not np.all(np.isfinite(v)):
        raise InputError(f"{name} must be finite, got {v.tolist()}")
    return v


def _pose(x) -> np.ndarray:
    if x is None:
        return np.eye(4)
    T = np.asarray(x, dtype=float)
    if T.shape != (4, 4) or not np.all(np.isfinite(T)):
        raise InputError(f"the base pose must be a finite 4×4 transform, got shape {T.shape}")
    R = T[:3, :3]
    if not np.allclose(R.T @ R, np.eye(3), atol=1e-9) or np.linalg.det(R) < 0:
        raise InputError("the base pose's rotation is not a proper rotation matrix")
    T = T.copy()
    T.setflags(write=False)
    return T


def _state(T: np.ndarray, w, pd, wd, pdd) -> BaseState:
    R = T[:3, :3]
    vel = np.concatenate([R.T @ w, R.T @ pd])
    acc = np.concatenate([R.T @ wd, R.T @ (pdd - np.cross(w, pd))])
    return BaseState(T, vel, acc)


class BaseMotion:
    """Base class: ``state(t)`` → BaseState. Subclasses: FixedBase, ConstantVelocity,
    ConstantAcceleration."""

    def state(self, t: float) -> BaseState:  # pragma: no cover - abstract
        raise NotImplementedError

    @property
    def moving(self) -> bool:
        """False only for a base that never moves."""
        return True


class FixedBase(BaseMotion):
    """A vehicle held still at ``pose`` (default: the world frame)."""

    def __init__(self, pose=None):
        self.pose = _pose(pose)

    def state(self, t: float) -> BaseState:
        return BaseState(self.pose, np.zeros(6), np.zeros(6))

    @property
    def moving(self) -> bool:
        return False


class ConstantAcceleration(BaseMotion):
    """From ``start`` (pose at t = 0) with ``linear_velocity`` and ``angular_velocity`` at
    t = 0 (world, m/s and rad/s), accelerating at constant ``linear_acceleration`` (m/s², of the
    vehicle origin) and ``angular_acceleration`` (rad/s²), all in world coordinates.

    The rotation is about a fixed world axis: angular velocity and acceleration must be
    parallel (or one of them zero).
    """

    def __init__(
        self,
        linear_acceleration=(0.0, 0.0, 0.0),
        angular_acceleration=(0.0, 0.0, 0.0),
        linear_velocity=(0.0, 0.0, 0.0),
        angular_velocity=(0.0, 0.0, 0.0),
        start=None,
    ):
        self.a = _vec3(linear_acceleration, "linear_acceleration")
        self.alpha = _vec3(angular_acceleration, "angular_acceleration")
        self.v0 = _vec3(linear_velocity, "linear_velocity")
        self.w0 = _vec3(angular_velocity, "angular_velocity")
        self.start = _pose(start)
        if np.linalg.norm(np.cross(self.w0, self.alpha)) > 1e-12 * (
            1.0 + np.linalg.norm(self.w0) * np.linalg.norm(self.alpha)
        ):
            raise InputError(
                "angular_velocity and angular_acceleration must be parallel (a rotation about "
                "a fixed axis)"
            )
        ref = self.alpha if np.any(self.alpha) else self.w0
        self.axis = ref / np.linalg.norm(ref) if np.any(ref) else np.array([0.0, 0.0, 1.0])

    def state(self, t: float) -> BaseState:
        t = float(t)
        w = self.w0 + self.alpha * t
        theta = float(self.axis @ (self.w0 * t + 0.5 * self.alpha * t * t))
        R = rot_axis(self.axis, theta) @ self.start[:3, :3]
        p = self.start[:3, 3] + self.v0 * t + 0.5 * self.a * t * t
        return _state(transform(R, p), w, self.v0 + self.a * t, self.alpha, self.a)


class ConstantVelocity(ConstantAcceleration):
    """From ``start`` at constant ``linear_velocity`` and ``angular_velocity`` (world)."""

    def __init__(
        self, linear_velocity=(0.0, 0.0, 0.0), angular_velocity=(0.0, 0.0, 0.0), start=None
    ):
        super().__init__(
            linear_velocity=linear_velocity, angular_velocity=angular_velocity, start=start
        )


def as_base_motion(base) -> BaseMotion:
    """None → FixedBase(); a 4×4 pose → FixedBase(pose); a BaseMotion as it is."""
    if base is None:
        return _WORLD
    if isinstance(base, BaseMotion):
        return base
    return FixedBase(base)


#: the default base: fixed at the world origin (immutable, shared)
_WORLD = FixedBase()
