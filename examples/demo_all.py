"""`make demo`: every task's demo on the shipped scenarios; figures under out/."""
import os
import subprocess
import sys

OUT = "out"
os.makedirs(OUT, exist_ok=True)
py = sys.executable


def sh(*args):
    print("$", " ".join(args), flush=True)
    subprocess.run(args, check=False)


sh(py, "examples/arm_seed.py", OUT)
for sc in ("seed-arm", "seed-car"):
    sh(py, "-m", "planarmp.cli", "plan", sc, "--planner", "ompl:RRTConnect", "--param", "simplify=true",
       "--json", f"{OUT}/{sc}-rrtconnect.json", "--plot", f"{OUT}/{sc}-rrtconnect.png",
       "--animate", f"{OUT}/{sc}-rrtconnect.mp4")
sh(py, "-m", "planarmp.cli", "plan", "seed-car", "--planner", "prm", "--plot", f"{OUT}/seed-car-prm.png")
for sc in ("seed-needle-1", "seed-needle-2"):
    sh(py, "-m", "planarmp.cli", "show", sc, "--out", f"{OUT}/{sc}.png")
sh(py, "-m", "planarmp.cli", "grid", "bench", "--sizes", "10,20,40,80,160,320,640", "--kind", "seed",
   "--seeds", "5", "--repeats", "3", "--out", f"{OUT}/grid-seed")
print(f"figures in {OUT}/")
