"""Random valid serial arms, for tests and benchmarks (reproducible from a seed)."""

from __future__ import annotations

import numpy as np

from hydroarm.model.build import build_model
from hydroarm.model.model import Model
from hydroarm.model.schema import inertia_dict


def random_inertia(rng: np.random.Generator, mass: float, size: float) -> dict:
    """A random physical inertia about the CoM: principal moments of a random solid box
    (always satisfying the triangle inequality), rotated by a random rotation."""
    dims = rng.uniform(0.2, 1.0, 3) * size
    a, b, c = dims**2
    moments = mass / 12.0 * np.array([b + c, a + c, a + b])
    Q, _ = np.linalg.qr(rng.normal(size=(3, 3)))
    return inertia_dict(Q @ np.diag(moments) @ Q.T)


def random_model_dict(
    n: int,
    seed: int = 0,
    convention: str = "mixed",
    prismatic: float = 0.2,
    payload: bool = False,
    armature: bool = False,
    tree: bool = False,
) -> dict:
    """The raw (TOML-like) dict of a random n-joint arm.

    ``convention``: "dh", "mdh", "origin" or "mixed" (a random one per joint); ``prismatic``:
    probability that a joint is prismatic; every link has a random mass (0.2-3 kg), CoM,
    inertia and one cylinder segment; ``payload`` adds a random payload; ``armature`` gives
    the joints random rotor inertias and gear ratios. ``tree``: every link hangs from a random
    earlier link or the base (the first from the base; the parents from a stream of their own,
    so the links are those of the chain with the same seed), and "dh" joints become "mdh" (a
    dh joint may not be one of several siblings).
    """
    rng = np.random.default_rng(seed)
    parents = np.random.default_rng([seed, 18]).integers(-1, np.arange(n), n)  # λ(i) < i
    links = []
    for i in range(n):
        conv = convention if convention != "mixed" else rng.choice(["dh", "mdh", "origin"])
        if tree and conv == "dh":
            conv = "mdh"
        jtype = "prismatic" if rng.random() < prismatic else "revolute"
        joint: dict = {"name": f"j{i + 1}", "type": jtype}
        if conv in ("dh", "mdh"):
            joint[conv] = {
                "d": float(rng.uniform(-0.3, 0.3)),
                "a": float(rng.uniform(-0.4, 0.4)),
                "alpha": float(rng.uniform(-np.pi, np.pi)),
                "theta": float(rng.uniform(-np.pi, np.pi)),
            }
        else:
            joint["origin"] = {
                "xyz": rng.uniform(-0.3, 0.3, 3).tolist(),
                "rpy": rng.uniform(-np.pi, np.pi, 3).tolist(),
            }
            joint["axis"] = rng.normal(size=3).tolist()
        if jtype == "prismatic":
            joint["limits"] = {"lower": -0.5, "upper": 0.5, "velocity": 1.0, "effort": 200.0}
        else:
            joint["limits"] = {"lower": -3.0, "upper": 3.0, "velocity": 3.0, "effort": 50.0}
        joint["friction"] = {
            "viscous": float(rng.uniform(0, 0.1)),
            "coulomb": float(rng.uniform(0, 0.2)),
        }
        if armature:
            joint["motor"] = {
                "rotor_inertia": float(rng.uniform(1e-6, 1e-4)),
                "gear_ratio": float(rng.uniform(10, 100)),
            }
        mass = float(rng.uniform(0.2, 3.0))
        start = rng.uniform(-0.3, 0.3, 3)
        end = start + rng.normal(size=3) * 0.2
        links.append(
            {
                "name": f"link{i + 1}",
                "mass": mass,
                "com": rng.uniform(-0.2, 0.2, 3).tolist(),
                "inertia": random_inertia(rng, mass, 0.3),
                "hydro": {
                    "segments": [
                        {
                            "start": start.tolist(),
                            "end": end.tolist(),
                            "diameter": float(rng.uniform(0.02, 0.12)),
                        }
                    ]
                },
                "joint": joint,
            }
        )
        if tree:
            links[-1]["parent"] = "base" if parents[i] < 0 else f"link{parents[i] + 1}"
    raw: dict = {
        "name": f"random{n}_{seed}",
        "links": links,
        "base": {
            "xyz": rng.uniform(-0.2, 0.2, 3).tolist(),
            "rpy": rng.uniform(-np.pi, np.pi, 3).tolist(),
        },
        "tool": {
            "xyz": rng.uniform(-0.1, 0.1, 3).tolist(),
            "rpy": rng.uniform(-np.pi, np.pi, 3).tolist(),
        },
    }
    if payload:
        pm = float(rng.uniform(0.1, 2.0))
        raw["payload"] = {
            "mass": pm,
            "com": rng.uniform(-0.1, 0.1, 3).tolist(),
            "inertia": random_inertia(rng, pm, 0.15),
            "hydro": {
                "segments": [{"start": [0.0, 0.0, 0.0], "end": [0.05, 0.0, 0.1], "diameter": 0.08}],
                "buoyancy_volume": 5e-4,
                "buoyancy_center": [0.02, 0.0, 0.05],
            },
        }
    return raw


def random_model(n: int, seed: int = 0, **kwargs) -> Model:
    """A random valid n-joint Model; see random_model_dict for the options."""
    raw = random_model_dict(n, seed, **kwargs)
    return build_model(raw, source=raw["name"])
