"""The base row: what the compiled kernels read of the base (the vehicle the arm is mounted on)
and of the environment at one instant, one flat float64 array of :data:`BASE_LEN` entries.

Each constant is the START of its block; nothing else in hydroarm holds an offset into it.

    block             start   length  meaning (mounting-frame axes unless said)
    v0                B_V0    6       the mounting frame's twist [ω; v] (rad/s, m/s)
    a0                B_A0    6       its spatial acceleration [ω̇; v̇] (rad/s², m/s²)
    gravity           B_G     3       g (m/s²)
    current           B_U     3       the uniform current's velocity (m/s)
    current's rate    B_UD    3       the current's world-frame time derivative (m/s²)
    vehicle rotation  B_RV    9       R world ← mounting frame, row-major
    vehicle origin    B_PV    3       the mounting frame's origin in the world (m)
    time              B_T     1       t (s)
"""

from __future__ import annotations

from typing import Final

#: length of a spatial (twist, acceleration) block
B_SPATIAL_LEN: Final = 6
#: length of a 3-vector block
B_VEC_LEN: Final = 3
#: length of the vehicle rotation block (3 × 3, row-major)
B_ROT_LEN: Final = 9

B_V0: Final = 0
B_A0: Final = B_V0 + B_SPATIAL_LEN
B_G: Final = B_A0 + B_SPATIAL_LEN
B_U: Final = B_G + B_VEC_LEN
B_UD: Final = B_U + B_VEC_LEN
B_RV: Final = B_UD + B_VEC_LEN
B_PV: Final = B_RV + B_ROT_LEN
B_T: Final = B_PV + B_VEC_LEN
#: entries of one base row
BASE_LEN: Final = B_T + 1

__all__ = [
    "BASE_LEN",
    "B_A0",
    "B_G",
    "B_PV",
    "B_ROT_LEN",
    "B_RV",
    "B_SPATIAL_LEN",
    "B_T",
    "B_U",
    "B_UD",
    "B_V0",
    "B_VEC_LEN",
]
