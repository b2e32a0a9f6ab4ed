"""Steerable needle: unicycle kinematics, forward only, discrete turn rates; the state is the tip."""
from __future__ import annotations

import math

import numpy as np

from .base import TWO_PI, Robot, SE2Metric, wrap


class Needle(SE2Metric, Robot):
    """Isosceles triangle trailing the tip: (0, 0), (-length, width/2), (-length, -width/2).

    xdot = r u_phi cos(theta), ydot = r u_phi sin(theta), thetadot = u_omega, u_omega in
    `turn_rates` (rad per unit time).  Only the tip must stay inside the workspace bounds.
    """

    kind = "needle"
    body_kind = "polygon"
    dim = 3
    angular = np.array([False, False, True])
    walls_in_clearance = False

    def __init__(self, length: float, width: float, wheel_radius: float, speed: float, turn_rates):
        vals = [length, width, wheel_radius, speed]
        if not all(np.isfinite(v) and v > 0 for v in vals):
            raise ValueError("needle length, width, wheel_radius and speed must be positive and finite")
        rates = np.unique(np.asarray(turn_rates, float))
        if rates.size == 0 or not np.all(np.isfinite(rates)):
            raise ValueError("turn_rates_deg must be a non-empty list of finite numbers")
        self.length, self.width = float(length), float(width)
        self.wheel_radius, self.speed = float(wheel_radius), float(speed)
        self.turn_rates = rates
        self.local_body = np.array([[0.0, 0.0], [-self.length, self.width / 2], [-self.length, -self.width / 2]])
        self.rho = float(np.hypot(self.length, self.width / 2))  # farthest body point from the tip
        self.metric_weights, self.metric_p = np.array([1.0, 1.0, self.rho]), 2

    @property
    def v(self) -> float:
        """Linear speed of the tip, r * u_phi (units per unit time)."""
        return self.wheel_radius * self.speed

    @property
    def min_turn_radius(self) -> float:
        wmax = np.abs(self.turn_rates).max()
        return float("inf") if wmax == 0 else self.v / wmax

    def propagate(self, S: np.ndarray, omega, t) -> np.ndarray:
        """Exact states after moving for time t (broadcast) with turn rate omega from tip states S."""
        S = np.asarray(S, float)
        omega = np.asarray(omega, float)
        t = np.asarray(t, float)
        x, y, th = S[..., 0], S[..., 1], S[..., 2]
        th1 = th + omega * t
        small = np.abs(omega) < 1e-12
        w = np.where(small, 1.0, omega)
        dx = np.where(small, self.v * t * np.cos(th), self.v / w * (np.sin(th1) - np.sin(th)))
        dy = np.where(small, self.v * t * np.sin(th), -self.v / w * (np.cos(th1) - np.cos(th)))
        return np.stack(np.broadcast_arrays(x + dx, y + dy, wrap(th1)), axis=-1)

    def propagate1(self, q, omega: float, t: float) -> tuple[float, float, float]:
        """Scalar `propagate` for one state (no numpy overhead: used in the inner loops)."""
        x, y, th = float(q[0]), float(q[1]), float(q[2])
        v = self.v
        if abs(omega) < 1e-12:
            return x + v * t * math.cos(th), y + v * t * math.sin(th), th
        th1 = th + omega * t
        x += v / omega * (math.sin(th1) - math.sin(th))
        y -= v / omega * (math.cos(th1) - math.cos(th))
        return x, y, (th1 + math.pi) % TWO_PI - math.pi

    def rollout(self, start, controls, durations) -> np.ndarray:
        """States (k+1, 3) reached by applying controls[i] = [u_phi, u_omega] for durations[i]."""
        S = [np.asarray(start, float)]
        for (uphi, om), d in zip(controls, durations):
            if abs(uphi - self.speed) > 1e-9:
                raise ValueError(f"u_phi must be {self.speed}, got {uphi}")
            S.append(self.propagate(S[-1], om, d))
        return np.array(S)

    def tip_arc_in_bounds(self, S, omega, T, bounds) -> np.ndarray:
        """(E,) whether the tip stays inside the bounds along each arc (exact: endpoints plus
        the circle's axis extremes that the arc passes)."""
        S, omega, T = np.atleast_2d(S), np.asarray(omega, float), np.asarray(T, float)
        (x0, x1), (y0, y1) = bounds
        inside = lambda P: (P[..., 0] >= x0) & (P[..., 0] <= x1) & (P[..., 1] >= y0) & (P[..., 1] <= y1)
        ok = inside(S) & inside(self.propagate(S, omega, T))
        turning = np.abs(omega) > 1e-12
        if turning.any():
            th0 = S[:, 2]
            dth = omega * T
            for k in range(4):  # heading at which the tip's x or y is extreme on the circle
                target = k * np.pi / 2
                # smallest time >= 0 at which the heading equals target (mod 2 pi), in the turn direction
                delta = np.where(omega > 0, (target - th0) % TWO_PI, (th0 - target) % TWO_PI)
                hit = turning & (delta <= np.abs(dth))
                if hit.any():
                    tk = np.where(hit, delta / np.where(turning, np.abs(omega), 1.0), 0.0)
                    ok &= ~hit | inside(self.propagate(S, omega, tk))
        return ok

    def arc_sweep_bound(self, omega, t) -> np.ndarray:
        """Bound on any body point's travel along an arc of turn rate omega lasting t."""
        return np.abs(t) * (self.v + self.rho * np.abs(omega))

    @property
    def local_polygon(self) -> np.ndarray:
        """The body polygon (k, 2), CCW, in the pose's frame."""
        return self.local_body

    def body(self, Q):
        Q = np.atleast_2d(np.asarray(Q, float))
        c, s = np.cos(Q[:, 2])[:, None], np.sin(Q[:, 2])[:, None]
        L = self.local_body
        x = Q[:, :1] + c * L[:, 0] - s * L[:, 1]
        y = Q[:, 1:2] + s * L[:, 0] + c * L[:, 1]
        return np.stack([x, y], axis=-1)

    def bound_points(self, Q):
        return np.atleast_2d(np.asarray(Q, float))[:, None, :2]

    def sweep_bound(self, A, B):
        D = self.difference(A, B)
        return np.hypot(D[..., 0], D[..., 1]) + self.rho * np.abs(D[..., 2])

    def describe(self):
        return {"type": "needle", "length": self.length, "width": self.width, "wheel_radius": self.wheel_radius,
                "speed": self.speed, "turn_rates": self.turn_rates.tolist()}
