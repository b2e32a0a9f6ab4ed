"""matplotlib figures and animations: scenes, robots along paths, roadmaps and trees."""
from __future__ import annotations

import os
import sys

import matplotlib

if "ipykernel" not in sys.modules and not os.environ.get("MPLBACKEND"):
    matplotlib.use("Agg")  # files only; a notebook keeps its inline figures
from typing import TYPE_CHECKING  # noqa: E402

import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib.patches import Polygon as MplPolygon  # noqa: E402

from . import outputs  # noqa: E402
from .errors import PlanarmpError  # noqa: E402

if TYPE_CHECKING:
    from .scenario.scene import Scenario, Scene

OBST_COLORS = ["#4c72b0", "#55a868", "#c44e52", "#8172b2", "#ccb974", "#64b5cd"]


def draw_scene(ax, scene: Scene):
    (x0, x1), (y0, y1) = scene.bounds
    ax.add_patch(MplPolygon([[x0, y0], [x1, y0], [x1, y1], [x0, y1]], closed=True, fill=False, ec="k", lw=1.2))
    closed = scene.closed or (True,) * len(scene.outlines)
    for i, (P, c) in enumerate(zip(scene.outlines, closed)):  # as the user gave them (non-convex: one patch)
        if c:
            ax.add_patch(MplPolygon(P, closed=True, fc=OBST_COLORS[i % len(OBST_COLORS)], alpha=0.6, ec="k", lw=0.8))
        else:  # a polyline wall
            ax.plot(P[:, 0], P[:, 1], "-", color=OBST_COLORS[i % len(OBST_COLORS)], lw=2.0, solid_capstyle="round")
    pad = 0.03 * scene.size
    ax.set_xlim(x0 - pad, x1 + pad)
    ax.set_ylim(y0 - pad, y1 + pad)
    ax.set_aspect("equal")


def draw_robot(ax, robot, q, color="k", alpha=1.0, lw=2.0, zorder=3):
    q = np.asarray(q, float)
    if robot.kind == "arm":
        P = robot.joints(q)[0]
        ax.plot(P[:, 0], P[:, 1], "-", color=color, alpha=alpha, lw=lw, zorder=zorder)
        ax.plot(P[:-1, 0], P[:-1, 1], "o", color=color, alpha=alpha, ms=3, zorder=zorder)
    else:
        for B in outlines(robot, q[None]):
            ax.add_patch(MplPolygon(B[0], closed=True, fc=color, alpha=0.35 * alpha, ec=color, lw=lw * 0.5,
                                    zorder=zorder))


def outlines(robot, Q) -> list[np.ndarray]:
    """A rigid body's outlines at states Q: a list of (m, k, 2), one per polygon of the body."""
    return robot.outlines_at(Q) if hasattr(robot, "outlines_at") else [robot.body(Q)]


def robot_trace(robot, Q):
    """Workspace points traced by the robot along states Q: end effector, or pose position."""
    Q = np.atleast_2d(Q)
    return robot.end_effector(Q) if robot.kind == "arm" else Q[:, :2]


def densify(robot, Q, per_edge=8):
    if len(Q) < 2:
        return Q
    t = np.linspace(0, 1, per_edge, endpoint=False)
    parts = [robot.interpolate(np.repeat(Q[i][None], per_edge, 0), np.repeat(Q[i + 1][None], per_edge, 0), t)
             for i in range(len(Q) - 1)]
    return np.vstack(parts + [Q[-1:]])


def path_dense(robot, result, per_edge: int = 8) -> np.ndarray:
    """States along a result's path for drawing: along the exact arcs when it carries controls
    (the needle), else along the straight edges."""
    Q = np.asarray(result.states)
    if len(Q) == 0:
        return Q
    if result.controls is None:
        return densify(robot, Q, per_edge)
    v = robot.v
    parts = []
    for q, (_, w), T in zip(Q[:-1], result.controls, result.durations):
        ds = 0.1 * max(1.0, 10 / per_edge)  # spacing of drawn states along the arc (units)
        n = max(2, int(np.ceil(v * T / ds)))
        t = np.linspace(0, T, n, endpoint=False)
        parts.append(robot.propagate(np.repeat(q[None], n, 0), w, t))
    return np.vstack(parts + [Q[-1:]])


def draw_needle_path(ax, sc: Scenario, result, tree: bool = True, footprints: int = 25):
    """One needle result on `ax`: the tree faintly, the footprint along the path, the tip trace."""
    robot = sc.robot
    draw_scene(ax, sc.scene)
    if tree and result.graph is not None and len(result.graph.get("edges", [])):
        from matplotlib.collections import LineCollection
        V, E = result.graph["vertices"], result.graph["edges"]
        ax.add_collection(LineCollection(np.stack([V[E[:, 0], :2], V[E[:, 1], :2]], 1), colors="0.75", lw=0.3,
                                         zorder=1))
    g = sc.goals[result.goal_index]
    ax.add_patch(plt.Circle(g.position, g.tolerance, color="tab:red", alpha=0.5, zorder=2))
    if result.success:
        D = path_dense(robot, result)
        for q in D[np.linspace(0, len(D) - 1, min(footprints, len(D))).astype(int)]:
            draw_robot(ax, robot, q, color="0.25", alpha=0.5, lw=0.8, zorder=3)
        ax.plot(D[:, 0], D[:, 1], "-", color="tab:orange", lw=1.2, zorder=4)
    draw_robot(ax, robot, sc.start, color="tab:green")


def _png(fig) -> bytes:
    import io
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=80)
    plt.close(fig)
    return buf.getvalue()


def draw_problem(ax, sc: Scenario, title: str) -> None:
    """The scene, the robot at its start (green) and at its goals (red; the needle's as discs)."""
    draw_scene(ax, sc.scene)
    draw_robot(ax, sc.robot, sc.start, color="tab:green")
    for g in sc.goals:
        if g.state is not None:
            draw_robot(ax, sc.robot, g.state, color="tab:red")
        else:
            ax.add_patch(plt.Circle(g.position, g.tolerance, color="tab:red", alpha=0.5))
    ax.set_title(title, fontsize=9)


def png_of_problem(sc: Scenario) -> bytes:
    """The scene, the robot at its start and goals, as PNG bytes (a notebook's picture)."""
    fig, ax = plt.subplots(figsize=(5, 5))
    draw_problem(ax, sc, sc.name)
    return _png(fig)


def png_of_result(result) -> bytes:
    """A result drawn on its scene (the path, the robot along it), as PNG bytes."""
    fig, ax = plt.subplots(figsize=(5, 5))
    draw_result(ax, result._scenario(), result)
    return _png(fig)


def plot_problem(sc: Scenario, out: str, title: str | None = None):
    fig, ax = plt.subplots(figsize=(6, 6))
    draw_problem(ax, sc, title or f"{sc.name}: start (green), goal (red)")
    save(fig, out)


FORWARD, REVERSE = "tab:blue", "tab:red"


def draw_driving_directions(ax, robot, Q, step: float | None = None):
    """A car-like path through the states Q: forward stretches in one colour, reverse ones in
    another, each cusp (change of direction) marked with a black cross."""
    step = step or 0.02 * robot.turning_radius
    labelled = set()
    for a, b in zip(Q[:-1], Q[1:]):
        c = robot.curve(a, b)
        s = 0.0
        for _, v in c.segments:
            n = max(2, int(np.ceil(abs(v) / step)) + 1)
            P = np.array([c.pose_at(t) for t in np.linspace(s, s + abs(v), n)])
            colour = FORWARD if v > 0 else REVERSE
            label = None if colour in labelled else ("forward" if v > 0 else "reverse")
            labelled.add(colour)
            ax.plot(P[:, 0], P[:, 1], "-", color=colour, lw=1.8, zorder=4, label=label)
            s += abs(v)
    prev, cusps = 0.0, []
    for a, b in zip(Q[:-1], Q[1:]):
        c = robot.curve(a, b)
        s = 0.0
        for _, v in c.segments:
            if prev and np.sign(v) != np.sign(prev):
                cusps.append(c.pose_at(s)[:2])
            s += abs(v)
            prev = v
    if cusps:
        C = np.array(cusps)
        ax.plot(C[:, 0], C[:, 1], "x", color="k", ms=9, mew=2, zorder=6, label=f"cusps ({len(C)})")
    ax.legend(loc="upper right", fontsize=7)


def draw_result(ax, sc: Scenario, result, states_dense=None, ghosts: int = 12):
    """The workspace with the robot at the start, the goal and ghosted along the path on `ax`;
    returns the dense path drawn."""
    draw_scene(ax, sc.scene)
    robot = sc.robot
    Q = np.asarray(result.states)
    D = states_dense if states_dense is not None else path_dense(robot, result)
    if len(Q):
        for q in D[np.linspace(0, len(D) - 1, min(ghosts, len(D))).astype(int)]:
            draw_robot(ax, robot, q, color="0.4", alpha=0.35, lw=1.2, zorder=2)
        if robot.kind == "carlike":
            draw_driving_directions(ax, robot, Q)
        else:
            tr = robot_trace(robot, D)
            ax.plot(tr[:, 0], tr[:, 1], "-", color="tab:orange", lw=1.5, zorder=4)
    draw_robot(ax, robot, sc.start, color="tab:green")
    g = sc.goals[result.goal_index]
    if g.state is not None:
        draw_robot(ax, robot, g.state, color="tab:red")
    else:
        ax.add_patch(plt.Circle(g.position, g.tolerance, color="tab:red", alpha=0.5))
    status = f"length {result.path_length:.3g}" if result.success else f"FAILED: {result.reason}"
    ax.set_title(f"{sc.name} | {result.planner} | {status} | {result.time_s:.2f} s", fontsize=9)
    return D


def draw_trajectory_panels(axes, traj) -> None:
    """v-t, a-t, steer-t and steer-rate-t of a trajectory on four axes, cusps marked."""
    t = traj.column("t")
    for ax, (col, label) in zip(axes, (("v", "v [m/s]"), ("a", "a [m/s²]"), ("steer", "steer [rad]"),
                                       ("steer_rate", "steer rate [rad/s]"))):
        ax.plot(t, traj.column(col), lw=1.2, color="tab:blue")
        for c in traj.cusp_times:
            ax.axvline(c, color="tab:orange", lw=0.8, ls=":")
        ax.axhline(0, color="0.7", lw=0.6)
        ax.set_ylabel(label, fontsize=8)
        ax.tick_params(labelsize=7)
        ax.grid(alpha=0.3)
    axes[-1].set_xlabel("t [s]", fontsize=8)


def plot_trajectory_panels(traj, title: str | None = None):
    """A figure of the four panels a parking engineer looks at first."""
    fig, axes = plt.subplots(4, 1, figsize=(7, 7), sharex=True)
    draw_trajectory_panels(axes, traj)
    axes[0].set_title(title or f"trajectory: {traj.duration:.1f} s, {len(traj.cusp_times)} cusps", fontsize=9)
    fig.tight_layout()
    return fig


def plot_result(sc: Scenario, result, out: str, states_dense=None, ghosts: int = 12):
    """Workspace with the robot at start, goal and ghosted along the path, plus the roadmap/tree
    projected on the first two coordinates when the planner returned one; with a trajectory, its
    v-t, a-t, steer-t and steer-rate-t panels instead of the graph."""
    if getattr(result, "trajectory", None) is not None:
        fig = plt.figure(figsize=(13, 6))
        grid = fig.add_gridspec(4, 2, width_ratios=(1.1, 1))
        ax = fig.add_subplot(grid[:, 0])
        draw_result(ax, sc, result, states_dense, ghosts)
        axes = [fig.add_subplot(grid[i, 1]) for i in range(4)]
        for a in axes[1:]:
            a.sharex(axes[0])
        draw_trajectory_panels(axes, result.trajectory)
        axes[0].set_title(f"trajectory: {result.trajectory.duration:.1f} s, {len(result.trajectory.cusp_times)} "
                          f"cusps", fontsize=9)
        fig.tight_layout()
        save(fig, out)
        return
    has_graph = result.graph is not None and len(result.graph.get("vertices", [])) > 0
    fig, axes = plt.subplots(1, 2 if has_graph else 1, figsize=(12 if has_graph else 6, 6))
    ax = axes[0] if has_graph else axes
    D = draw_result(ax, sc, result, states_dense, ghosts)
    robot = sc.robot
    if has_graph:
        ax2 = axes[1]
        V, E = result.graph["vertices"], result.graph["edges"]
        if len(E):
            seg = np.stack([V[E[:, 0], :2], V[E[:, 1], :2]], 1)
            # edges that wrap around an angle are drawn as dots only
            short = np.abs(seg[:, 0] - seg[:, 1]).max(1) < np.pi if robot.kind == "arm" else np.ones(len(seg), bool)
            from matplotlib.collections import LineCollection
            ax2.add_collection(LineCollection(seg[short], colors="0.6", lw=0.4))
        ax2.plot(V[:, 0], V[:, 1], ".", color="0.3", ms=2)
        if len(result.states):
            ax2.plot(D[:, 0], D[:, 1], "-", color="tab:orange", lw=1.5)
        labels = ("joint 1 [rad]", "joint 2 [rad]") if robot.kind == "arm" else ("x", "y")
        ax2.set_xlabel(labels[0]); ax2.set_ylabel(labels[1])
        ax2.set_title(f"{'roadmap' if 'prm' in result.planner.lower() else 'tree'}: {len(V)} nodes, {len(E)} edges",
                      fontsize=9)
        if robot.kind == "arm":
            ax2.set_xlim(-np.pi, np.pi); ax2.set_ylim(-np.pi, np.pi)
        else:
            (x0, x1), (y0, y1) = sc.scene.bounds
            ax2.set_xlim(x0, x1); ax2.set_ylim(y0, y1)
        ax2.set_aspect("equal")
    save(fig, out)


#: the most frames a trajectory's real-time animation draws (longer ones play faster, and say so)
MAX_TRAJECTORY_FRAMES = 1200


def _trajectory_frames(traj, fps: int):
    """Poses at 1/fps s steps of a trajectory (faster than real time past MAX_TRAJECTORY_FRAMES),
    their times, and the speed-up."""
    n = int(np.ceil(traj.duration * fps)) + 1
    speed = max(1.0, n / MAX_TRAJECTORY_FRAMES)
    ts = np.minimum(np.arange(min(n, MAX_TRAJECTORY_FRAMES)) * speed / fps, traj.column("t")[-1])
    return traj.at(ts, "x", "y", "theta"), ts, speed


def animate_result(sc: Scenario, result, out: str, states_dense=None, frames: int = 80, fps: int = 20):
    """MP4 (ffmpeg from imageio-ffmpeg) or GIF, chosen by the file suffix; GIF if MP4 fails.  A
    result with a trajectory plays in real time, with the clock and the speed and steering shown."""
    import imageio.v2 as imageio
    robot = sc.robot
    traj = getattr(result, "trajectory", None)
    if traj is not None:
        D, times, speed = _trajectory_frames(traj, fps)
        idx = np.arange(len(D))
        v_steer = traj.at(times, "v", "steer")
    else:
        D = states_dense if states_dense is not None else path_dense(robot, result, 16)
        idx = np.linspace(0, len(D) - 1, min(frames, len(D))).astype(int)
    tr = robot_trace(robot, D)
    images = []
    fig, ax = plt.subplots(figsize=(5, 5), dpi=80)
    for k in idx:
        ax.clear()
        draw_scene(ax, sc.scene)
        ax.plot(tr[:k + 1, 0], tr[:k + 1, 1], "-", color="tab:orange", lw=1.2)
        draw_robot(ax, robot, D[k], color="k")
        title = f"{sc.name} | {result.planner}"
        if traj is not None:
            v, st = v_steer[k]
            title += (f"\nt = {times[k]:5.1f} s, v = {v:+.2f} m/s, steer = {np.degrees(st):+5.1f} deg"
                      + (f" ({speed:.1f}x real time)" if speed > 1 else ""))
        ax.set_title(title, fontsize=9)
        fig.canvas.draw()
        images.append(np.asarray(fig.canvas.buffer_rgba())[..., :3].copy())
    plt.close(fig)
    ext = os.path.splitext(out)[1].lower()
    if ext not in outputs.OUTPUT_SUFFIXES["animation"]:
        raise PlanarmpError(f"{out}: unknown animation format {ext or '(no suffix)'!r} (use .mp4 or .gif)")
    if ext == ".mp4":
        try:
            with outputs.atomic_output(out) as tmp:
                imageio.mimsave(tmp, images, fps=fps, format="FFMPEG", macro_block_size=1)
            return out
        except Exception:  # no working ffmpeg: a GIF beside it instead
            out = out[:-4] + ".gif"
    with outputs.atomic_output(out) as tmp:
        imageio.mimsave(tmp, images, duration=1.0 / fps, format="GIF")
    return out


def save(fig, out: str):
    """Write atomically: a partial figure never appears under `out`."""
    ext = os.path.splitext(out)[1].lower()
    if ext not in outputs.OUTPUT_SUFFIXES["plot"]:
        plt.close(fig)
        raise PlanarmpError(f"{out}: unknown plot format {ext or '(no suffix)'!r} "
                            f"(use {', '.join(outputs.OUTPUT_SUFFIXES['plot'])})")
    try:
        with outputs.atomic_output(out) as tmp:
            fig.savefig(tmp, dpi=110, bbox_inches="tight", format=os.path.splitext(out)[1][1:] or "png")
    finally:
        plt.close(fig)


def plot_potential(sc: Scenario, field, result, out: str, heading: float | None = None, frames: int = 5):
    """Left: the potential over the workspace for the car's centre at a fixed heading (log colour
    scale), with the path.  Right: the car's footprint along the path and the forces (-grad U) at
    the control points on a few frames."""
    robot = sc.robot
    th = float(sc.goals[result.goal_index].state[2] if heading is None else heading)
    X, Y, Z = field.grid(th, 110)
    fig, (a1, a2) = plt.subplots(1, 2, figsize=(13, 6))
    from .validity.batch import BatchChecker
    valid = BatchChecker(robot, sc.scene).valid_mask(np.c_[X.ravel(), Y.ravel(), np.full(X.size, th)]).reshape(X.shape)
    L = np.where(valid, np.log10(np.clip(Z, 1e-3, None)), np.nan)  # colliding poses left blank
    cs = a1.contourf(X, Y, L, levels=30, cmap="viridis")
    fig.colorbar(cs, ax=a1, label="log10 U (centre at fixed heading)")
    for P, c in zip(sc.scene.outlines, sc.scene.closed or (True,) * len(sc.scene.outlines)):
        if c:
            a1.add_patch(MplPolygon(P, closed=True, fc="w", alpha=0.8, ec="k", lw=0.8))
        else:
            a1.plot(P[:, 0], P[:, 1], "-", color="w", lw=2.0)
    a1.set_aspect("equal")
    a1.set_title(f"potential at heading {np.degrees(th):.0f} deg", fontsize=9)
    draw_scene(a2, sc.scene)
    if result.success:
        D = path_dense(robot, result, 12)
        for A in (a1, a2):
            A.plot(D[:, 0], D[:, 1], "-", color="tab:orange", lw=1.5)
        for q in D[np.linspace(0, len(D) - 1, min(30, len(D))).astype(int)]:
            draw_robot(a2, robot, q, color="0.4", alpha=0.35, lw=1.0, zorder=2)
        for q in D[np.linspace(0, len(D) - 1, frames).astype(int)]:
            pts, F = field.forces(q)
            n = np.linalg.norm(F, axis=1, keepdims=True)
            Fu = F / np.maximum(n, 1e-12) * np.minimum(n, 3.0) * 0.15  # arrows capped for readability
            a2.quiver(pts[:, 0], pts[:, 1], Fu[:, 0], Fu[:, 1], color="tab:purple", angles="xy", scale_units="xy",
                      scale=1, width=0.004, zorder=5)
    draw_robot(a2, robot, sc.start, color="tab:green")
    draw_robot(a2, robot, sc.goals[result.goal_index].state, color="tab:red")
    status = f"length {result.path_length:.2f}" if result.success else f"FAILED: {result.reason}"
    a2.set_title(f"{sc.name} | {result.planner} | {status} | forces at the control points (purple)", fontsize=9)
    save(fig, out)
