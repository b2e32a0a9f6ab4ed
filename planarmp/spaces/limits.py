"""What a car-like car can drive: its wheelbase and its speed, acceleration and steering-rate
limits (SI units, radians), the kinematic bicycle model's parameters."""
from __future__ import annotations

import math
from dataclasses import dataclass


@dataclass(frozen=True)
class DriveLimits:
    """A car-like car's drive limits.  The bicycle model is about the pose point (a real car's
    rear axle): x' = v cos(theta), y' = v sin(theta), theta' = v tan(steer) / wheelbase."""

    #: distance from the pose point (rear axle) to the front axle [m]
    wheelbase: float
    #: largest speed forward, abs(v) [m/s]
    speed: float
    #: largest acceleration, abs(dv/dt) [m/s^2]
    accel: float
    #: largest steering rate, abs(d steer / dt) [rad/s]
    steer_rate: float
    #: largest speed in reverse [m/s] (default: `speed`)
    reverse_speed: float | None = None
    #: largest jerk, abs(d^2 v / dt^2) [m/s^3]; None: unlimited
    jerk: float | None = None

    def __post_init__(self):
        for name in ("wheelbase", "speed", "accel", "steer_rate", "reverse_speed", "jerk"):
            v = getattr(self, name)
            if v is not None and not (math.isfinite(v) and v > 0):
                raise ValueError(f"{name} must be a positive finite number, got {v!r}")

    @property
    def reverse(self) -> float:
        """Largest speed in reverse [m/s]."""
        return self.speed if self.reverse_speed is None else self.reverse_speed

    def max_steer(self, turning_radius: float) -> float:
        """The steering bound of a car of this wheelbase turning at `turning_radius` [rad]."""
        return math.atan(self.wheelbase / turning_radius)
