"""`make demo`: every task's demo on the shipped scenarios; figures and animations under out/."""
import os
import subprocess
import sys

OUT = "out"
os.makedirs(OUT, exist_ok=True)
py = sys.executable
failed = []


def sh(*args):
    print("$", " ".join(args), flush=True)
    if subprocess.run(args, check=False).returncode != 0:
        failed.append(" ".join(args))


# Task 1, the arm: the course report's PRM and RRT results, pictures and animations
sh(py, "examples/arm_seed.py", OUT)
# Task 2, the car: potential field (seed scene, trap, slot) beside OMPL
sh(py, "examples/car_seed.py", OUT)
# Task 3, the needle: the 2x3 panel of the course report's goals per planner, animations, smoothness study
sh(py, "examples/needle_seed.py", OUT)
sh(py, "examples/needle_smoothness.py", OUT, "--seeds", "2")
# OMPL's planners through the same contract
for sc in ("seed-arm", "seed-car"):
    sh(py, "-m", "planarmp.cli", "plan", sc, "--planner", "ompl:RRTConnect", "--param", "simplify=true",
       "--json", f"{OUT}/{sc}-rrtconnect.json", "--plot", f"{OUT}/{sc}-rrtconnect.png",
       "--animate", f"{OUT}/{sc}-rrtconnect.mp4")
# Car-like cars: Hybrid A* parks, turns round and weaves (forward blue, reverse red, cusps marked)
for sc in ("parking-parallel", "parking-garage", "three-point-turn", "dubins-slalom"):
    sh(py, "-m", "planarmp.cli", "plan", sc, "--planner", "hybrid-astar", "--json", f"{OUT}/{sc}.json",
       "--plot", f"{OUT}/{sc}.png", "--animate", f"{OUT}/{sc}.mp4")
# Task 4, grid mazes: the course report's four plots with medians over maze seeds
sh(py, "-m", "planarmp.cli", "grid", "bench", "--sizes", "10,20,40,80,160,320,640", "--kind", "seed",
   "--seeds", "5", "--repeats", "3", "--out", f"{OUT}/grid-seed")
print(f"figures in {OUT}/")
if failed:
    print("some demos failed:\n  " + "\n  ".join(failed))
    sys.exit(1)
