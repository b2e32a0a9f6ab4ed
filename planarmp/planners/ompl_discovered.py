"""Every planner of the installed OMPL that planarmp does not declare by hand, discovered from the
binding: `ompl:NAME` for each geometric planner, `ompl-control:NAME` for each control planner
constructible from a SpaceInformation alone.  Their parameters are the binding's setX/getX pairs
(a bool, int or float value; `planner.params()` is not converted by the wheel), named in
snake_case, with the defaults of a fresh planner; planarmp adds its own (`checker`, `simplify`,
and `max_time` for optimising planners).  Planners that grid a projection (the KPIECE family,
PDST) get one to the plane: the arm's end effector, a car's or the needle's pose point.
"""
from __future__ import annotations

import functools
import re

from .._lazy import lazy_module
from .base import CHECKER_PARAM, Param
from .objectives import PARAMS as OBJECTIVE_PARAMS
from .registry import _REGISTRY, register

O = lazy_module("planarmp.planners.ompl_binding")

#: planners that optimise path length: planarmp's contract, first solution then `max_time` more
OPTIMISING = re.compile(r".*star$|^(FMT|BFMT|AORRTC|SST|CForest|LBTRRT)$")
#: planners growing a tree from the goal backwards: a forward-only (Dubins) car cannot drive it
BACKWARD = {"BKPIECE1", "LBKPIECE1", "BFMT", "AORRTC", "RRTConnect"}
#: planners that cannot run on the arm's SO(2)^n, with OMPL's reason
NOT_ON_ARM = {"AORRTC": "OMPL's AORRTC samples with PathLengthDirectInfSampler, which \"only supports RealVector, SE2, "
                        "SE3, Dubins, and ReedsShepp state spaces\" (the arm's is a compound of SO(2)), and under the "
                        "objective that works around it for BIT* it stops on a \"zero-length path\""}
#: planners that hang on a car-like car, with the reason (found by the conformance test's wall clock)
NOT_ON_CARLIKE = {"AORRTC": "OMPL 2.0.1's AORRTC never returns on it (three-point-turn, seed 1: still running after "
                            "its time limit): its neighbour search (AOXRRTConnect::findNeighbour) walks past the end "
                            "of its candidate list, without a bound, when the radius search of its GNAT tree misses "
                            "the tree's root, as it can under the car's curve distance"}
#: control planners that need a projection though they have no setter for it
PROJECTED_CONTROL = {"PDST", "KPIECE1"}
MAX_TIME = Param("max_time", float, 1.0, "seconds of optimisation after the first solution (within the time "
                 "limit)", lo=0, hi=1e6)


def _params(settings: dict) -> tuple[Param, ...]:
    out = []
    for name, v in settings.items():
        if name in ("Name",):
            continue
        t = type(v)
        help_ = f"OMPL's {name} (set{name}); default as a fresh planner has it"
        if name == "Range":
            help_ += " (0: OMPL configures it at setup, 0.2 of the space's extent)"
        out.append(Param(O.snake(name), t, v, help_) if t is bool else
                   Param(O.snake(name), t, v, help_, lo=0, hi=1e9))
    return tuple(out)


def _geometric(name: str, cls_name: str, settings: dict, optimising: bool, projected: bool):
    from .ompl_geometric import _simple
    return _simple(name, lambda si: getattr(O.og, cls_name)(si), objective=optimising, uses_range=False,
                   projected=projected, configure=lambda planner, values: O.apply_settings(planner, settings, values))


def discover() -> None:
    """Register every planner of the installed binding not registered yet."""
    from .ompl_control import _PARAMS as CONTROL_PARAMS
    from .ompl_control import _make
    found = O.all_planner_settings()
    classes = O.geometric_planner_classes()
    for cls_name, settings in sorted(found["geometric"].items()):
        name = f"ompl:{cls_name}"
        if name in _REGISTRY or cls_name not in classes or settings is None:
            continue
        optimising = bool(OPTIMISING.match(cls_name))
        projected = hasattr(classes[cls_name], "setProjectionEvaluator")
        params = (CHECKER_PARAM, *_params(settings)) + ((MAX_TIME, *OBJECTIVE_PARAMS) if optimising else ())
        refuses = {"dubins": "it grows a tree from the goal backwards, which a forward-only car cannot drive (Dubins "
                             "curves are not symmetric)"} if cls_name in BACKWARD else {}
        robots = ("arm", "car", "carlike")
        if cls_name in NOT_ON_CARLIKE:
            refuses = {**refuses, "dubins": NOT_ON_CARLIKE[cls_name], "reeds-shepp": NOT_ON_CARLIKE[cls_name]}
        if cls_name in NOT_ON_ARM:
            robots, refuses = ("car", "carlike"), {**refuses, "arm": NOT_ON_ARM[cls_name]}
        register(name, robots, params,
                 f"OMPL {cls_name} (discovered from the binding{'; optimises path length' if optimising else ''}"
                 f"{'; projection: end effector / pose point' if projected else ''})",
                 refuses=refuses, kernels=("state-checker", "ompl"), deterministic=False,
                 check=functools.partial(O.check_settings, settings))(
            _geometric(name, cls_name, settings, optimising, projected))
    for cls_name, settings in sorted(found["control"].items()):
        name = f"ompl-control:{cls_name}"
        if name in _REGISTRY:
            continue
        if settings is None:  # not constructible from a SpaceInformation alone (Syclop needs a decomposition)
            continue
        register(name, ("needle",), CONTROL_PARAMS + _params(settings),
                 f"OMPL control {cls_name} (discovered from the binding)", kernels=("state-checker", "ompl"),
                 deterministic=False)(_make(cls_name, settings, cls_name in PROJECTED_CONTROL))


discover()
