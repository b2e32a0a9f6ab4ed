"""The course report's Task 2 and the two harder car scenes: the potential-field planner beside OMPL.

For seed-car, car-trap and car-slot: the potential over the workspace with the path, the car's
footprint and control-point forces, an animation, and the same scene solved by OMPL's
RRTConnect.  Usage: python examples/car_seed.py [OUT_DIR]"""
import os
import sys

from planarmp.fields.potential import CarPotential
from planarmp.planners import Problem, run
from planarmp.scenario.scene import load_scenario
from planarmp.viz import animate_result, plot_potential, plot_result

OUT = sys.argv[1] if len(sys.argv) > 1 else "out"


def main():
    os.makedirs(OUT, exist_ok=True)
    for name in ("seed-car", "car-trap", "car-slot"):
        sc = load_scenario(name)
        pb = Problem.from_scenario(sc)
        res = run(pb, "potential", seed=1, time_limit=30)
        s = res.stats
        print(f"{name}: potential {'reached the goal' if res.success else 'FAILED: ' + str(res.reason)} in "
              f"{res.time_s:.2f} s; {s['descent_steps']} descent steps, {s['walk_steps']} walk steps, "
              f"{s['escapes']} escapes" + (f", length {res.path_length:.2f}" if res.success else ""))
        plot_potential(sc, CarPotential(sc.robot, sc.scene, sc.goals[0].state), res, os.path.join(OUT, f"{name}-potential.png"))
        if res.success:
            animate_result(sc, res, os.path.join(OUT, f"{name}-potential.mp4"))
        ref = run(pb, "ompl:RRTConnect", seed=1, params={"simplify": True})
        print(f"{name}: ompl:RRTConnect {'length %.2f' % ref.path_length if ref.success else ref.reason} in {ref.time_s:.2f} s")
        plot_result(sc, ref, os.path.join(OUT, f"{name}-rrtconnect.png"))


if __name__ == "__main__":
    main()
