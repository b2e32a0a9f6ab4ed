"""Artificial potential for the car in SE(2), on body control points (compiled with numba).

Per control point i (body frame l_i, world p_i(q), goal position g_i = p_i(q_goal)):
  attractive  U = zeta d^2 / 2 for d <= rho_goal, else rho_goal zeta d - zeta rho_goal^2 / 2
              (the course report's quadratic/conic pair, continuous with its gradient at rho_goal), with
              d = |p_i - g_i| (the course report's) or d = NF1_i(p_i), the workspace navigation function
              of g_i (`navigation`: the geodesic distance around obstacles, no local minima);
  repulsive   U = eta (1/rho - 1/q_star)^2 / 2 for rho <= q_star, rho the distance from p_i to
              each obstacle and to each workspace wall, with gradient
              -eta (1/rho - 1/q_star) (1/rho^2) grad rho.
Obstacle vertices also repel the nearest point of the car's edges (a vertex can press into the
car's long side where no corner feels it); by the envelope theorem that point is held fixed in
the body frame for the gradient.  Configuration-space gradient: grad U = sum_i J_i(q)^T grad_p U_i
with J_i the 2 x 3 Jacobian of the body point with respect to (x, y, heading).
Units: positions in workspace units, heading in radians; U is dimensionless energy.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..geometry import ObstacleSet
from ..jit.compiled import njit, on_warm_up
from ..spaces.car import Car
from .navigation import NavigationGrid, distance_and_gradient


@dataclass(frozen=True)
class FieldParams:
    zeta: float = 1.0       # attractive gain
    rho_goal: float = 2.0     # quadratic/conic switch distance (workspace units)
    eta: float = 0.05       # repulsive gain
    q_star: float = 0.6     # repulsion range (workspace units)


@njit(cache=True)
def _seg_closest(px, py, ax, ay, bx, by):
    dx, dy = bx - ax, by - ay
    L2 = dx * dx + dy * dy
    t = 0.0 if L2 == 0.0 else ((px - ax) * dx + (py - ay) * dy) / L2
    t = min(1.0, max(0.0, t))
    return ax + t * dx, ay + t * dy


@njit(cache=True, inline="always")
def _closest_on_ring(px, py, V, o, k):
    """(squared distance, closest point) from (px, py) to the closed polygon V[o, :k]."""
    best, bx, by = 1e300, 0.0, 0.0
    for e in range(k):
        f = (e + 1) % k
        cx, cy = _seg_closest(px, py, V[o, e, 0], V[o, e, 1], V[o, f, 0], V[o, f, 1])
        dd = (px - cx) ** 2 + (py - cy) ** 2
        if dd < best:
            best, bx, by = dd, cx, cy
    return best, bx, by


@njit(cache=True)
def _rep(rho, eta, qs):
    """(U, dU/drho) of the repulsive potential at distance rho."""
    if rho >= qs:
        return 0.0, 0.0
    r = max(rho, 1e-9)
    a = 1.0 / r - 1.0 / qs
    return 0.5 * eta * a * a, -eta * a / (r * r)


@njit(cache=True)
def field(q, local, goal_pts, corners_local, V, K, bounds, zeta, rho_goal, eta, qs, NF, nav, grad, forces):
    """U(q); fills grad (3,) with dU/dq and forces (p, 2) with -grad_p U at each control point.
    nav = (ox, oy, h, blend, on): with on, control point i's attractive distance is the
    navigation function NF[i] (a grid over the workspace), else the Euclidean distance."""
    x, y, th = q[0], q[1], q[2]
    c, s = math.cos(th), math.sin(th)
    grad[:] = 0.0
    U = 0.0
    for i in range(local.shape[0]):
        lx, ly = local[i, 0], local[i, 1]
        px, py = x + c * lx - s * ly, y + s * lx + c * ly
        gx, gy = 0.0, 0.0  # grad_p U_i
        if nav[4] > 0:
            d, ux, uy = distance_and_gradient(NF[i], nav[0], nav[1], nav[2], goal_pts[i, 0], goal_pts[i, 1],
                                              nav[3], px, py)
        else:
            dx, dy = px - goal_pts[i, 0], py - goal_pts[i, 1]
            d = math.sqrt(dx * dx + dy * dy)
            ux, uy = (dx / d, dy / d) if d > 0 else (0.0, 0.0)
        if d <= rho_goal:  # U = zeta d^2 / 2, grad = zeta d grad d
            U += 0.5 * zeta * d * d
            gx += zeta * d * ux; gy += zeta * d * uy
        else:
            U += rho_goal * zeta * d - 0.5 * zeta * rho_goal * rho_goal
            gx += rho_goal * zeta * ux; gy += rho_goal * zeta * uy
        for o in range(V.shape[0]):  # obstacles: distance from the point to the polygon boundary
            best, bx, by = _closest_on_ring(px, py, V, o, K[o])
            rho = math.sqrt(best)
            if rho < qs:
                u, du = _rep(rho, eta, qs)
                U += u
                r = max(rho, 1e-12)
                gx += du * (px - bx) / r; gy += du * (py - by) / r
        for w in range(4):  # walls: x0, x1, y0, y1
            if w == 0:
                rho, nx, ny = px - bounds[0], 1.0, 0.0
            elif w == 1:
                rho, nx, ny = bounds[1] - px, -1.0, 0.0
            elif w == 2:
                rho, nx, ny = py - bounds[2], 0.0, 1.0
            else:
                rho, nx, ny = bounds[3] - py, 0.0, -1.0
            if rho < qs:
                u, du = _rep(rho, eta, qs)
                U += u
                gx += du * nx; gy += du * ny
        # J_i^T grad_p
        grad[0] += gx; grad[1] += gy
        grad[2] += gx * (-s * lx - c * ly) + gy * (c * lx - s * ly)
        forces[i, 0], forces[i, 1] = -gx, -gy
    # obstacle vertices repel the nearest point on the car's edges
    m = corners_local.shape[0]
    car = np.empty((1, m, 2))  # the car's corners in the world
    for k in range(m):
        car[0, k, 0] = x + c * corners_local[k, 0] - s * corners_local[k, 1]
        car[0, k, 1] = y + s * corners_local[k, 0] + c * corners_local[k, 1]
    for o in range(V.shape[0]):
        for k in range(K[o]):
            vx, vy = V[o, k, 0], V[o, k, 1]
            best, ex, ey = _closest_on_ring(vx, vy, car, 0, m)
            rho = math.sqrt(best)
            if rho < qs:
                u, du = _rep(rho, eta, qs)
                U += u
                r = max(rho, 1e-12)
                gx, gy = du * (ex - vx) / r, du * (ey - vy) / r
                lx, ly = c * (ex - x) + s * (ey - y), -s * (ex - x) + c * (ey - y)  # body frame
                grad[0] += gx; grad[1] += gy
                grad[2] += gx * (-s * lx - c * ly) + gy * (c * lx - s * ly)
    return U


class CarPotential:
    """The potential of one car problem: value, gradient and per-point forces at poses."""

    def __init__(self, car: Car, scene, goal_pose, params: FieldParams = FieldParams(), control_points=None,
                 navigation: "NavigationGrid | None" = None):
        self.car, self.scene, self.params = car, scene, params
        self.local = np.ascontiguousarray(car.local_corners if control_points is None else control_points, float)
        self.goal_pose = np.asarray(goal_pose, float)
        self.goal_pts = np.ascontiguousarray(car.points_at(self.goal_pose[None], self.local)[0])
        ob = ObstacleSet.from_polygons(scene.obstacles)
        self.V = np.ascontiguousarray(ob.V) if len(ob) else np.zeros((0, 3, 2))
        self.K = np.ascontiguousarray(ob.K if ob.K is not None else np.zeros(0, np.int64), dtype=np.int64)
        (x0, x1), (y0, y1) = scene.bounds
        self.bounds = np.array([x0, x1, y0, y1], float)
        self._g = np.zeros(3)
        self._f = np.zeros((len(self.local), 2))
        self.navigation = navigation
        if navigation is None:
            self.NF, self.nav = np.zeros((len(self.local), 2, 2)), np.zeros(5)
        else:
            self.NF = np.ascontiguousarray(np.stack([navigation.field(g) for g in self.goal_pts]))
            self.nav = np.array([navigation.ox, navigation.oy, navigation.h, navigation.blend, 1.0])

    def value_and_gradient(self, q) -> tuple[float, np.ndarray]:
        p = self.params
        U = field(np.asarray(q, float), self.local, self.goal_pts, self.car.local_corners, self.V, self.K, self.bounds,
                  p.zeta, p.rho_goal, p.eta, p.q_star, self.NF, self.nav, self._g, self._f)
        return U, self._g.copy()

    def value(self, q) -> float:
        return self.value_and_gradient(q)[0]

    def forces(self, q) -> tuple[np.ndarray, np.ndarray]:
        """(control point positions (p, 2), forces -grad_p U at them (p, 2))."""
        self.value_and_gradient(q)
        return self.car.points_at(np.asarray(q, float)[None], self.local)[0], self._f.copy()

    def grid(self, heading: float, n: int = 120) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """U over the workspace for the car's centre at a fixed heading (for plots)."""
        (x0, x1), (y0, y1) = self.scene.bounds
        X, Y = np.meshgrid(np.linspace(x0, x1, n), np.linspace(y0, y1, n))
        Z = np.array([self.value((a, b, heading)) for a, b in zip(X.ravel(), Y.ravel())]).reshape(X.shape)
        return X, Y, Z


@on_warm_up("potential")
def _warm_up(kind: str) -> None:
    from ..scenario.scene import Scene
    scene = Scene.build(((0, 10), (0, 10)), [[(4, 4), (6, 4), (5, 6)]])
    CarPotential(Car(1.0, 0.5), scene, (8.0, 8.0, 0.0)).value_and_gradient((2.0, 2.0, 0.3))
    CarPotential(Car(1.0, 0.5), scene, (8.0, 8.0, 0.0),
                 navigation=NavigationGrid(scene, 1.0, 0.2)).value_and_gradient((2.0, 2.0, 0.3))
