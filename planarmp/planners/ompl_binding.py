"""The one place that knows OMPL 2.0.1's Python binding quirks.

* states: no ScopedState; states come from `si.allocState()` and are copied by value;
  conversion to and from numpy rows lives here only (`to_ompl`, `from_ompl`);
* the global RNG's seed generator is reseeded before every run (`seed_ompl`);
* the default log level is DEBUG (lowered on import);
* validity callbacks must return a Python bool;
* approximate solutions are failures (`exact_solution`).
"""
from __future__ import annotations

import ctypes
import itertools
import math
import os
import re
import threading
import time

import numpy as np
from ompl import base as ob
from ompl import control as oc
from ompl import geometric as og
from ompl import util as ou

from ..errors import PlannerError
from ..jit.compiled import on_warm_up
from ..spaces import Arm, Car, CarLike, Needle
from ..spaces.base import Robot

ou.setLogLevel(ou.LOG_ERROR)



def seed_ompl(seed: int) -> bool:
    """Seed OMPL's process-global RNG for one run: the one place planarmp does.

    OMPL draws every new RNG's seed (each planner's, each sampler's) from one seed generator;
    `RNG.setSeed` reseeds that generator even after seeds were drawn (OMPL logs an error that
    it "already started", silenced here).  Each run builds its planner and samplers afresh
    after this call, so the seed alone fixes its stream: a second goal of one `plan`, a second
    `planarmp.plan` call and a fresh process give the same path for the same seed.  Returns
    True (the run is reproducible from its seed; `reproducible_seed` in its stats)."""
    level = ou.getLogLevel()
    ou.setLogLevel(ou.LOG_NONE)
    try:
        # OMPL rejects 0 as "no seed": map the user's seed to a positive value.
        ou.RNG.setSeed(int(seed) % (2**31 - 2) + 1)
    finally:
        ou.setLogLevel(level)
    return True


def geometric_space(robot: Robot, bounds) -> ob.StateSpace:
    if isinstance(robot, Arm):
        sp = ob.CompoundStateSpace()
        for _ in range(robot.dim):
            sp.addSubspace(ob.SO2StateSpace(), 1.0)
        return sp
    if isinstance(robot, CarLike):  # OMPL's own curve spaces (their distance is the curve length)
        sp = ob.DubinsStateSpace(robot.turning_radius) if robot.steering == "dubins" else \
            ob.ReedsSheppStateSpace(robot.turning_radius)
        bd = ob.RealVectorBounds(2)
        (x0, x1), (y0, y1) = bounds
        bd.setLow(0, x0); bd.setHigh(0, x1); bd.setLow(1, y0); bd.setHigh(1, y1)
        sp.setBounds(bd)
        return sp
    if isinstance(robot, (Car, Needle)):
        sp = ob.SE2StateSpace()
        bd = ob.RealVectorBounds(2)
        (x0, x1), (y0, y1) = bounds
        bd.setLow(0, x0); bd.setHigh(0, x1); bd.setLow(1, y0); bd.setHigh(1, y1)
        sp.setBounds(bd)
        # the robot's weight on rotation (rho, the body's half-diagonal: a radian of heading
        # costs what it moves the corners), so that OMPL's range, goal threshold and lengths
        # mean what planarmp's do: OMPL's distance is then |dxy| + rho |dtheta|, planarmp's
        # sqrt(|dxy|^2 + (rho dtheta)^2) -- equal for pure translations and pure rotations,
        # within a factor sqrt(2) for mixed motions
        sp.setSubspaceWeight(1, float(robot.rho))
        return sp
    raise TypeError(f"no OMPL space for {type(robot).__name__}")


def to_ompl(robot: Robot, st, q) -> None:
    """Write numpy configuration q into OMPL state st."""
    if isinstance(robot, Arm):
        for i in range(robot.dim):
            st[i].value = float(q[i])
    else:
        st.setX(float(q[0])); st.setY(float(q[1])); st.setYaw(float(q[2]))


def from_ompl(robot: Robot, st) -> list[float]:
    if isinstance(robot, Arm):
        return [st[i].value for i in range(robot.dim)]
    return [st.getX(), st.getY(), st.getYaw()]


def path_array(robot: Robot, path) -> np.ndarray:
    return robot.normalize(np.array([from_ompl(robot, s) for s in path.getStates()], float))


# ---- reading states fast ---------------------------------------------------------------------
# `space.serialize(buffer, state)` copies a state's doubles into memory in one C++ call (~0.07 us),
# against ~0.5-0.8 us for reading SO2 components one by one (measured: benchmarks/ompl_callbacks.py).
# The bindings take the buffer as a void* capsule; nanobind only accepts capsules it recognises
# by the name "nb_handle".  The numpy array must outlive the capsule: `StateBuffer` keeps both.
_capsule_new = ctypes.pythonapi.PyCapsule_New
_capsule_new.restype = ctypes.py_object
_capsule_new.argtypes = [ctypes.c_void_p, ctypes.c_char_p, ctypes.c_void_p]


class StateBuffer:
    """A float64 array of a space's state layout (SO2^n: the angles; SE2: x, y, yaw) that OMPL
    states are copied into (`load`) and out of (`store`) in one call."""

    def __init__(self, space, dim: int):
        if space.getSerializationLength() != 8 * dim:
            raise TypeError(f"state layout of {space.getName()} is not {dim} doubles")
        self.array = np.zeros(dim)
        self._cap = _capsule_new(self.array.ctypes.data, b"nb_handle", None)
        ser, de, cap = space.serialize, space.deserialize, self._cap
        self.load = lambda st: ser(cap, st)
        self.store = lambda st: de(st, cap)


def make_checker(robot: Robot, checker, space):
    """A Python function validity checker (returning a Python bool, as the bindings require)
    over `checker` (compiled: one serialize + one compiled call; FCL: its Python method)."""
    if hasattr(checker, "bind"):
        return _per_thread(space, robot.dim, lambda bufs: checker.bind("is_valid", bufs[0].array), 1)
    read = _reader(robot)
    return lambda s: checker.is_valid(read(s))


def _reader(robot: Robot):
    if isinstance(robot, Arm):
        n = robot.dim
        return lambda s: [s[i].value for i in range(n)]
    return lambda s: (s.getX(), s.getY(), s.getYaw())


def _per_thread(space, dim: int, make, nstates: int):
    """fn(*states) -> bool: copy the states into buffers and call the compiled check bound to
    them.  OMPL may call back from its own threads (PRM*'s roadmap thread): only the main
    thread uses the fast shared buffers; another thread gets buffers of its own."""
    main = threading.get_ident()
    bufs = [StateBuffer(space, dim) for _ in range(nstates)]
    fast = make(bufs)
    others: dict[int, tuple] = {}
    get_ident = threading.get_ident

    def other(states):
        key = get_ident()
        if key not in others:
            b = [StateBuffer(space, dim) for _ in range(nstates)]
            others[key] = (b, make(b))
        b, f = others[key]
        for buf, st in zip(b, states):
            buf.load(st)
        return f()

    if nstates == 1:
        load = bufs[0].load

        def one(s):
            if get_ident() != main:
                return other((s,))
            load(s)
            return fast()
        return one
    load_a, load_b = bufs[0].load, bufs[1].load

    def two(s1, s2):
        if get_ident() != main:
            return other((s1, s2))
        load_a(s1)
        load_b(s2)
        return fast()
    return two


class CertifiedMotionValidator(ob.MotionValidator):
    """OMPL motion validator with the checker's certificate (clearance over sweep bound,
    bisection cover): OMPL cannot return a path that clips a corner."""

    def __init__(self, si, robot: Robot, checker, space):
        super().__init__(si)
        if hasattr(checker, "bind"):
            self._check = _per_thread(space, robot.dim, lambda b: checker.bind("motion_valid", b[0].array,
                                                                               b[1].array), 2)
        else:
            read = _reader(robot)
            self._check = lambda s1, s2: checker.motion_valid(read(s1), read(s2))
        # A Reeds-Shepp edge may be driven either way (RRTConnect's goal tree, PRM*'s roadmap),
        # and where two shortest words tie, the curve b -> a need not be a -> b reversed: a
        # motion is valid only when both curves are free.
        self._both = isinstance(robot, CarLike) and robot.reverses

    def checkMotion(self, s1, s2, *rest):  # (s1, s2) or (s1, s2, lastValid) overloads
        if self._both:
            return bool(self._check(s1, s2)) and bool(self._check(s2, s1))
        return bool(self._check(s1, s2))


def geometric_setup(problem, goal_threshold: float = 1e-9, checker: str = "compiled"):
    """SimpleSetup for a geometric problem with the chosen checker and certified motions.

    Returns (ss, si, checker).
    """
    robot = problem.robot
    space = geometric_space(robot, problem.scene.bounds)
    ss = og.SimpleSetup(space)
    si = ss.getSpaceInformation()
    chk = problem.single_checker(checker)
    ss.setStateValidityChecker(make_checker(robot, chk, space))
    si.setMotionValidator(CertifiedMotionValidator(si, robot, chk, space))
    s, g = si.allocState(), si.allocState()
    to_ompl(robot, s, problem.start)
    to_ompl(robot, g, problem.goal.state)
    ss.setStartAndGoalStates(s, g, goal_threshold)
    return ss, si, chk


class _PlaneProjection(ob.ProjectionEvaluator):
    """A projection to the plane for the planners that grid a projection (the KPIECE family,
    PDST): the end effector for the arm, the pose point for cars and the needle; cells of
    `cell` workspace units."""

    def __init__(self, space, robot: Robot, cell: float):
        super().__init__(space)
        self.robot, self.cell = robot, float(cell)

    def getDimension(self):
        return 2

    def defaultCellSizes(self):
        self.cellSizes_ = [self.cell, self.cell]

    def project(self, state, out):
        r = self.robot
        if isinstance(r, Arm):
            a, x, y = 0.0, float(r.base[0]), float(r.base[1])
            for i in range(r.dim):
                a += state[i].value
                x += r.lengths[i] * math.cos(a)
                y += r.lengths[i] * math.sin(a)
            out[0], out[1] = x, y
        else:
            out[0], out[1] = state.getX(), state.getY()


def register_plane_projection(space, robot: Robot, scene) -> None:
    """Give the arm's space a default projection to the plane: the end effector, in cells of 1/20
    of the workspace (OMPL's SE(2) spaces project to x, y themselves, in C++)."""
    if not isinstance(robot, Arm):  # OMPL's SE(2) spaces register their own x, y projection at setup
        return
    proj = _PlaneProjection(space, robot, scene.size / 20.0)
    space.registerDefaultProjection(proj)
    _keep.append(proj)  # the space holds it in C++; Python must too, while the process lives


_keep: list = []


def geometric_planner_classes() -> dict[str, type]:
    """Every geometric planner class the installed binding exposes, by name."""
    return {n: c for n, c in vars(og).items() if isinstance(c, type) and issubclass(c, ob.Planner)}


def control_planner_classes() -> dict[str, type]:
    return {n: c for n, c in vars(oc).items() if isinstance(c, type) and issubclass(c, ob.Planner)}


def snake(name: str) -> str:
    """CacheCC -> cache_cc, ExtendedFMT -> extended_fmt, KNearest -> k_nearest."""
    return re.sub(r"(?<=[a-z0-9])(?=[A-Z])|(?<=[A-Z])(?=[A-Z][a-z])", "_", name).lower()


def check_settings(settings: dict, values: dict) -> None:
    """Refuse (PlannerError) the settings OMPL 2.0.1 cannot run: its RRT* family
    (InformedRRTstar, SORRTstar) dereferences a missing sampler, and the process dies (SIGSEGV),
    when ordered sampling is on and informed sampling off."""
    if "OrderedSampling" in settings and "InformedSampling" in settings:
        ordered = values.get("ordered_sampling", settings["OrderedSampling"])
        if ordered and not values.get("informed_sampling", settings["InformedSampling"]):
            raise PlannerError("ordered_sampling needs informed_sampling (OMPL crashes on ordered sampling "
                               "without an informed sampler): set informed_sampling=true or ordered_sampling=false")


def apply_settings(planner, settings: dict, values: dict) -> None:
    """Set each setting whose (snake_case) parameter in `values` differs from its default."""
    check_settings(settings, values)
    for name in settings:
        key = snake(name)
        if key in values and values[key] != settings[name]:
            getattr(planner, "set" + name)(values[key])


def all_planner_settings() -> dict[str, dict]:
    """{"geometric": {name: settings or None}, "control": {...}} of the installed binding, read in
    a child process (constructing a planner starts OMPL's process-global RNG, after which it can
    no longer be seeded) and cached per OMPL version beside the compiled kernels."""
    import json
    import subprocess
    import sys
    from importlib.metadata import PackageNotFoundError, version

    from ..jit.compiled import cache_dir
    try:
        ompl_version = version("ompl")
    except PackageNotFoundError:
        ompl_version = "unknown"
    path = cache_dir() / f"ompl-planners-{ompl_version}.json"
    try:
        return json.loads(path.read_text())
    except (OSError, ValueError):
        pass
    code = "from planarmp.planners.ompl_binding import _dump_settings; _dump_settings()"
    p = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    line = next((x for x in p.stdout.splitlines() if x.startswith("{")), None)
    if line is None:  # the binding cannot be probed: no planner beyond the declared ones
        return {"geometric": {}, "control": {}}
    data = json.loads(line)
    try:
        tmp = path.with_suffix(f".{os.getpid()}.tmp")
        tmp.write_text(line)
        os.replace(tmp, path)
    except OSError:
        pass
    return data


def _dump_settings() -> None:
    import json
    import sys
    ou.setLogLevel(ou.LOG_NONE)
    out = {"geometric": {n: planner_settings(c) for n, c in geometric_planner_classes().items()},
           "control": {n: planner_settings(c) for n, c in control_planner_classes().items()}}
    sys.stdout.write(json.dumps(out) + "\n")
    sys.stdout.flush()
    os._exit(0)


def planner_settings(cls) -> dict[str, object] | None:
    """{setting: default} of a planner class: its setX/getX pairs whose value is a bool, int or
    float, read from a fresh planner on a small SE(2) space (before OMPL's own self-configuration,
    so a range reads 0: configured by OMPL at setup)."""
    sp = ob.SE2StateSpace()
    bd = ob.RealVectorBounds(2)
    bd.setLow(0.0); bd.setHigh(1.0)
    sp.setBounds(bd)
    if cls in control_planner_classes().values():
        cs = oc.RealVectorControlSpace(sp, 1)
        cb = ob.RealVectorBounds(1)
        cb.setLow(-1.0); cb.setHigh(1.0)
        cs.setBounds(cb)
        si = oc.SpaceInformation(sp, cs)
    else:
        si = ob.SpaceInformation(sp)
    try:
        planner = cls(si)
    except Exception:  # not constructible from a SpaceInformation alone (e.g. Syclop)
        return None
    # kept alive while the process lives: the binding crashes freeing a planner that never ran
    _keep.append((sp, si, planner))
    out = {}
    for attr in sorted(dir(planner)):
        # getters of objects are skipped: a fresh planner's problem definition is null (reading
        # it crashes the binding), and projections and names are no parameters
        # FreeSpaceVolume is the space's measure, computed at setup: no parameter either
        if attr[3:] in ("ProblemDefinition", "ProjectionEvaluator", "Name", "SpaceInformation", "FreeSpaceVolume"):
            continue
        if attr.startswith("get") and hasattr(planner, "set" + attr[3:]):
            try:
                v = getattr(planner, attr)()
            except Exception:
                continue
            if isinstance(v, (bool, int, float)):
                out[attr[3:]] = v
    return out


# ---- control planning (the needle) ---------------------------------------------------------
class _TipGoal(ob.GoalSampleableRegion):
    """Tip within `tol` of (gx, gy), heading free; samples the disc for goal biasing."""

    def __init__(self, si, gx: float, gy: float, tol: float):
        super().__init__(si)
        self.gx, self.gy = float(gx), float(gy)
        self.setThreshold(float(tol))
        self.rng = ou.RNG()

    def distanceGoal(self, s):
        return math.hypot(s.getX() - self.gx, s.getY() - self.gy)

    def sampleGoal(self, s):
        r = self.getThreshold() * math.sqrt(self.rng.uniform01())
        a = self.rng.uniformReal(-math.pi, math.pi)
        s.setX(self.gx + r * math.cos(a)); s.setY(self.gy + r * math.sin(a))
        s.setYaw(self.rng.uniformReal(-math.pi, math.pi))

    def maxSampleCount(self):
        return 2**31  # must fit a C++ unsigned int


def rate_index(u: float, m: int) -> int:
    """Raw OMPL control value in [-0.5, m - 0.5] -> index of a discrete turn rate (uniform)."""
    return max(0, min(m - 1, int(round(u))))


def control_setup(problem, checker, step: float, min_steps: int, max_steps: int, margin: float):
    """oc.SimpleSetup for the needle: SE2 + a 1-D RealVectorControlSpace whose value is rounded
    to one of the discrete turn rates inside the propagator (OMPL cannot sample discrete controls
    from Python).  A state is valid when its tip is a step's sagitta inside the bounds and its
    clearance exceeds `margin` (half a step's body sweep, so no corner is clipped between checked
    steps); the start only needs to be valid.  `checker`: a StateChecker (propagation and
    clearance compiled, states read by serialization) or an FclChecker (Python propagation).
    Returns (ss, si, goal, counters)."""
    robot: Needle = problem.robot
    rates = [float(w) for w in robot.turn_rates]
    m = len(rates)
    space = geometric_space(robot, problem.scene.bounds)
    cspace = oc.RealVectorControlSpace(space, 1)
    cb = ob.RealVectorBounds(1)
    cb.setLow(-0.5); cb.setHigh(m - 0.5)
    cspace.setBounds(cb)
    ss = oc.SimpleSetup(cspace)
    si = ss.getSpaceInformation()
    counters = {"propagations": 0}

    sx, sy, sth = (float(v) for v in problem.start)
    # an arc deviates from its chord by at most its sagitta: keep the tip that far inside the
    # bounds at every checked state, so the tip cannot leave the box between two of them
    wmax = float(np.abs(robot.turn_rates).max())
    sag = robot.v / wmax * (1.0 - math.cos(0.5 * wmax * step)) if wmax > 0 else 0.0
    (x0, x1), (y0, y1) = problem.scene.bounds
    x0, x1, y0, y1 = x0 + sag, x1 - sag, y0 + sag, y1 - sag
    eps = checker.eps

    if hasattr(checker, "bind"):
        inp, out = StateBuffer(space, 3), StateBuffer(space, 3)
        load_in, store_out, arr = inp.load, out.store, inp.array
        step_to = checker.bind_propagate(inp.array, out.array)
        clear = checker.bind("clearance", inp.array, cap=2.0 * margin + eps)

        def propagate(start, control, duration, result):
            counters["propagations"] += 1
            load_in(start)
            step_to(rates[rate_index(control[0], m)], duration)
            store_out(result)

        def valid(s) -> bool:
            load_in(s)
            x, y, th = arr.tolist()
            if x == sx and y == sy and th == sth:
                return clear() > eps
            if not (x0 <= x <= x1 and y0 <= y <= y1):
                return False
            return clear() > margin
    else:
        def propagate(start, control, duration, result):
            counters["propagations"] += 1
            x, y, th = robot.propagate1((start.getX(), start.getY(), start.getYaw()),
                                        rates[rate_index(control[0], m)], duration)
            result.setX(x); result.setY(y); result.setYaw(th)  # start may alias result: read first

        def valid(s) -> bool:
            q = (s.getX(), s.getY(), s.getYaw())
            if q == (sx, sy, sth):
                return bool(checker.clearance(q) > eps)
            if not (x0 <= q[0] <= x1 and y0 <= q[1] <= y1):
                return False
            return bool(checker.clearance(q) > margin)

    ss.setStatePropagator(propagate)
    ss.setStateValidityChecker(valid)
    si.setPropagationStepSize(float(step))
    si.setMinMaxControlDuration(int(min_steps), int(max_steps))
    st = si.allocState()
    to_ompl(robot, st, problem.start)
    ss.setStartState(st)
    goal = _TipGoal(si, problem.goal.position[0], problem.goal.position[1], problem.goal.tolerance)
    ss.setGoal(goal)
    return ss, si, goal, counters


def control_path(robot: Needle, ss) -> tuple[list[int], np.ndarray]:
    """The solution as (turn-rate indices, durations) per control segment."""
    path = oc.PathControl(ss.getSolutionPath())
    m = len(robot.turn_rates)
    idx = [rate_index(c[0], m) for c in path.getControls()]
    return idx, np.array(path.getControlDurations(), float)


def control_planner(name: str, si):
    """Construct a control planner of the installed binding by name."""
    return control_planner_classes()[name](si)


def path_length_objective(si, robot: Robot):
    """Path length as OMPL's optimisation objective.  For the arm's compound of SO2 spaces,
    OMPL's informed sampler for path length (BIT*) throws ("only supports RealVector, SE2, ...");
    wrapped in a MultiOptimizationObjective the cost is the same, and OMPL falls back to its
    rejection sampler, which works on any space."""
    obj = ob.PathLengthOptimizationObjective(si)
    if isinstance(robot, Arm):
        multi = ob.MultiOptimizationObjective(si)
        multi.addObjective(obj, 1.0)
        return multi
    return obj


class RateObjective(ob.OptimizationObjective):
    """An objective integrating a rate per metric unit along the path (`objectives.Objective`):
    a motion costs its length times the mean of its ends' rates; its heuristic, the length times
    the least rate anywhere (admissible, so BIT*'s and the informed samplers' bounds hold)."""

    def __init__(self, si, rate, min_rate: float):
        super().__init__(si)
        self._si, self._rate, self._min_rate = si, rate, float(min_rate)

    def stateCost(self, s):
        return ob.Cost(self._rate(s))

    def motionCost(self, s1, s2):
        return ob.Cost(0.5 * self._si.distance(s1, s2) * (self._rate(s1) + self._rate(s2)))

    def motionCostHeuristic(self, s1, s2):
        return ob.Cost(self._min_rate * self._si.distance(s1, s2))


def objective(si, problem, obj):
    """OMPL's objective for planarmp's `obj`: path length as OMPL has it; a clearance objective as
    a `RateObjective` on planarmp's compiled clearance (a checker of its own: the objective's
    clearance evaluations are not collision checks, and are not counted as such)."""
    if not obj.uses_clearance:
        return path_length_objective(si, problem.robot)
    from ..validity.state import StateChecker
    chk = StateChecker(problem.robot, problem.scene)
    clearance = _per_thread(si.getStateSpace(), problem.robot.dim, lambda b: chk.bind("clearance", b[0].array), 1)
    w_len, w_clear, offset = obj.w_len, obj.w_clear, obj.offset

    def rate(s) -> float:
        return w_len + w_clear / (max(clearance(s), 0.0) + offset)
    return RateObjective(si, rate, obj.min_rate)


def solve_then_optimise(ss, planner, time_limit: float, max_time: float, progress: list | None = None):
    """Plan until the first exact solution (within `time_limit` s), then optimise it for at most
    `max_time` more seconds (never past the time limit).  Returns (status, seconds to the first
    solution or None).  `progress`: filled with (seconds, best cost) at each improvement that
    OMPL reports while it optimises (planners with `bestCost`; others: the first solution only).

    Binding quirks: RRT* and BIT* publish their solution only when solve() returns, so the first
    phase stops on their `bestCost()` becoming finite (a Python termination condition); a batch
    planner without `bestCost` (FMT, BFMT, AORRTC) runs one solve, its whole run; PRM*
    runs a second C++ thread that would deadlock on a Python condition, so it is solved in
    doubling time slices (its roadmap persists between calls) until it has a solution."""
    t0 = time.perf_counter()
    deadline = t0 + time_limit
    best = getattr(planner, "bestCost", None)
    seen = [math.inf]

    def note() -> None:
        if progress is not None and best is not None:
            c = best().value()
            if c < seen[0]:
                seen[0] = c
                progress.append((time.perf_counter() - t0, c))
    if best is not None:
        status = ss.solve(ptc_fn(lambda: time.perf_counter() > deadline or math.isfinite(best().value())))
    elif not hasattr(planner, "milestoneCount"):
        # a batch planner (FMT, BFMT, ...): one solve is its whole run, and a second one finds
        # its start states already taken ("invalid start"): no optimisation phase after it
        status = ss.solve(ptc_time(time_limit))
        return status, (time.perf_counter() - t0) if exact_solution(status) else None
    else:
        slice_s = 0.05
        while True:
            status = ss.solve(ptc_time(max(1e-3, min(slice_s, deadline - time.perf_counter()))))
            if exact_solution(status) or time.perf_counter() >= deadline:
                break
            slice_s *= 2
    if not exact_solution(status):
        return status, None
    first = time.perf_counter() - t0
    note()
    end = min(deadline, time.perf_counter() + max_time)
    if end > time.perf_counter():
        if best is not None and progress is not None:
            def stop() -> bool:
                note()
                return time.perf_counter() > end
            status = ss.solve(ptc_fn(stop))
        else:
            status = ss.solve(ptc_time(end - time.perf_counter()))
    note()
    return status, first


def exact_solution(status) -> bool:
    return status.getStatus() == ob.PlannerStatus.EXACT_SOLUTION


#: graphs larger than this are drawn from an even subset of their vertices, without edges: read
#: one vertex at a time through the binding, a 100,000-vertex tree would take seconds
MAX_GRAPH = 20_000


def planner_data(robot: Robot, si, planner, full: bool = False) -> dict[str, np.ndarray]:
    """Roadmap or tree of an OMPL planner as numpy vertices and edges (for plots), with its
    vertex count (`count`, exact even when the drawn graph is a subset; `full`: never a subset)."""
    pd = ob.PlannerData(si)
    planner.getPlannerData(pd)
    n = pd.numVertices()
    small = full or n <= MAX_GRAPH
    keep = range(n) if small else range(0, n, -(-n // MAX_GRAPH))
    V = np.array([from_ompl(robot, pd.getVertex(i).getState()) for i in keep], float).reshape(-1, robot.dim)
    if small:
        # PlannerData lists each undirected edge from both ends: keep one copy
        ends = [pd.getEdges(i) for i in range(n)]
        J = np.fromiter(itertools.chain.from_iterable(ends), dtype=np.int64)
        I = np.repeat(np.arange(n, dtype=np.int64), np.fromiter(map(len, ends), dtype=np.int64, count=n))
        key = np.unique(np.minimum(I, J) * n + np.maximum(I, J))
        E = np.column_stack([key // max(n, 1), key % max(n, 1)])
    else:
        E = np.zeros((0, 2), np.int64)
    return {"vertices": V, "edges": E, "count": n}


#: share of a time limit (past 2 s) kept for what follows OMPL's search: reading a planner's tree
#: or roadmap costs ~6 us a vertex in C++ (KPIECE1 on a 30-s parking case: 370,000 vertices, 2.1 s),
#: and the call must return within its limit plus max(1 s, 10%)
FINISH_RESERVE = 0.06


def search_budget(time_limit: float) -> float:
    """Seconds of a `time_limit` OMPL's search may use (the rest reads its result)."""
    return time_limit * (1.0 - FINISH_RESERVE) if time_limit > 2.0 else time_limit


def ptc_time(seconds: float):
    return ob.timedPlannerTerminationCondition(float(seconds))


def ptc_fn(fn):
    return ob.PlannerTerminationCondition(fn)


__all__ = ["oc", "control_setup", "control_path", "control_planner", "og", "ob", "ou", "math", "seed_ompl",
           "geometric_setup", "path_array", "exact_solution", "planner_data", "to_ompl", "from_ompl", "ptc_time",
           "ptc_fn", "geometric_space", "make_checker", "search_budget"]


@on_warm_up("ompl")
def _warm_up(kind: str) -> None:
    """OMPL's binding loaded (this module's import: the extension, ~50 ms) and a state space and
    setup made, before any timer; nothing is solved, so OMPL's global RNG is left as it is."""
    og.SimpleSetup(geometric_space(Car(1.0, 0.5), ((0.0, 10.0), (0.0, 10.0))))
