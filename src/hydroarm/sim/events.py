"""``Event``: one thing that happened during a run, for simulations and grasps alike.

A simulation records a joint entering its position limit ("joint_limit"), a saturated
torque ("saturation": one event per interval at the effort limit), a divergence
("diverged") and a fixed step whose local error estimate exceeds the scenario's
step_tolerance ("step_error", docs/simulation.md); a prescribed run a required torque beyond a
joint's effort limit ("effort_limit"); a grasp (hydroarm.sensors.gripper) records what its
controller noticed ("contact", "gripped", "lock", "unlock", "slip", "recovered", "drop",
"guard", "missed"). Times in s, forces in N, joints and fingers as 0-based indices (None: not
one joint or finger).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

from hydroarm.errors import InputError

#: Event kinds of a simulation run (hydroarm.sim.result.Result.events).
SIMULATION_EVENT_KINDS = ("joint_limit", "saturation", "diverged", "effort_limit", "step_error")
#: Event kinds of a grasp (hydroarm.sensors.gripper.GripRun.events).
GRIP_EVENT_KINDS = (
    "contact",
    "gripped",
    "lock",
    "unlock",
    "slip",
    "recovered",
    "drop",
    "guard",
    "missed",
)
EVENT_KINDS = SIMULATION_EVENT_KINDS + GRIP_EVENT_KINDS


def _index(name: str, value: Any) -> int | None:
    if value is None:
        return None
    if isinstance(value, bool) or not hasattr(value, "__index__") or int(value) < 0:
        raise InputError(f"event {name} must be None or an index >= 0, got {value!r}")
    return int(value)


@dataclass(frozen=True, kw_only=True)
class Event:
    """One event (keyword-only): ``time`` (s), ``kind`` (one of EVENT_KINDS), ``joint`` or
    ``finger`` (0-based index; None: none in particular), ``message`` (a sentence for a
    reader) and ``force`` (N: a grasp controller's force estimate then; None otherwise)."""

    time: float
    kind: str
    joint: int | None = None
    finger: int | None = None
    message: str = ""
    force: float | None = None

    def __post_init__(self) -> None:
        try:
            t = math.nan if isinstance(self.time, bool) else float(self.time)
        except (TypeError, ValueError):
            t = math.nan
        if not math.isfinite(t):
            raise InputError(f"event time must be a finite number of seconds, got {self.time!r}")
        object.__setattr__(self, "time", t)
        if self.kind not in EVENT_KINDS:
            raise InputError(f"event kind must be one of {EVENT_KINDS}, got {self.kind!r}")
        object.__setattr__(self, "joint", _index("joint", self.joint))
        object.__setattr__(self, "finger", _index("finger", self.finger))
        if not isinstance(self.message, str):
            raise InputError(f"event message must be a string, got {self.message!r}")
        if self.force is not None:
            object.__setattr__(self, "force", float(self.force))

    def to_dict(self) -> dict[str, Any]:
        """The event as plain JSON data: time, kind, message, and joint / finger / force
        when set."""
        out: dict[str, Any] = {"time": self.time, "kind": self.kind}
        for name in ("joint", "finger", "force"):
            value = getattr(self, name)
            if value is not None:
                out[name] = value
        out["message"] = self.message
        return out

    @classmethod
    def from_dict(cls, data: Any) -> Event:
        """The Event of ``data`` (an Event, or a mapping as to_dict gives: time, kind and
        optionally joint, finger, message, force)."""
        if isinstance(data, Event):
            return data
        if not hasattr(data, "keys"):
            raise InputError(f"an event must be an Event or a dict, got {type(data).__name__}")
        unknown = set(data) - {"time", "kind", "joint", "finger", "message", "force"}
        if unknown:
            raise InputError(f"event has unknown keys {sorted(unknown)}")
        missing = [k for k in ("time", "kind") if k not in data]
        if missing:
            raise InputError(f"event lacks {', '.join(missing)}")
        return cls(**data)


__all__ = ["EVENT_KINDS", "GRIP_EVENT_KINDS", "SIMULATION_EVENT_KINDS", "Event"]
