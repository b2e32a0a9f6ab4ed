"""The compiled angle wrap every kernel uses (the numpy one is `spaces.base.wrap`)."""
from __future__ import annotations

import math

from ..jit.compiled import njit
from .base import TWO_PI


@njit(cache=True)
def wrap_angle(a):
    """a in [-pi, pi), unchanged (bit for bit) when already there, like `spaces.base.wrap`.
    One add or subtract brings an angle within (-3 pi, 3 pi) into range (a float modulo costs
    ~8 ns more); anything farther takes the modulo."""
    if a >= math.pi:
        a -= TWO_PI
    elif a < -math.pi:
        a += TWO_PI
    if a >= math.pi or a < -math.pi:
        return (a + math.pi) % TWO_PI - math.pi
    return a
