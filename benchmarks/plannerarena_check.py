"""Open a planarmp benchmark database in OMPL's Planner Arena and take a picture of its progress
(convergence) plot: the check that `planarmp bench --progress` writes what Planner Arena reads.

    python -m venv /tmp/pa && /tmp/pa/bin/pip install plannerarena
    planarmp bench seed-car --planners aorrtc,ompl:RRTstar --runs 5 --time-limit 2 --progress --out pa/
    python benchmarks/plannerarena_check.py pa/results.db --arena-python /tmp/pa/bin/python \\
        --out docs/figures/plannerarena-progress.png

Planner Arena (a Shiny app) runs from its own environment (`--arena-python`) on a port of this
machine; headless Chromium (Debian's, driven by Playwright) opens it, picks the Progress tab and
waits for the plot.  Exit status 0 only when the plot was drawn and no error shows on the page.
"""
from __future__ import annotations

import argparse
import os
import socket
import subprocess
import sys
import time

SERVE = "from shiny._main import run_app; from plannerarena.app import app; run_app(app, host='127.0.0.1', port={port})"


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def wait_for(port: int, seconds: float) -> bool:
    end = time.monotonic() + seconds
    while time.monotonic() < end:
        try:
            with socket.create_connection(("127.0.0.1", port), timeout=0.5):
                return True
        except OSError:
            time.sleep(0.2)
    return False


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("db", help="a results.db written by `planarmp bench --progress`")
    ap.add_argument("--arena-python", default=sys.executable, help="a Python with plannerarena installed")
    ap.add_argument("--out", default="plannerarena-progress.png")
    ap.add_argument("--chromium", default="/usr/bin/chromium")
    args = ap.parse_args()
    from playwright.sync_api import sync_playwright
    port = free_port()
    env = {**os.environ, "DATABASE": os.path.abspath(args.db)}
    server = subprocess.Popen([args.arena_python, "-c", SERVE.format(port=port)], env=env,
                              stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
    try:
        if not wait_for(port, 60):
            print(f"plannerarena_check: Planner Arena did not start: {server.stderr.read()[-400:]}", file=sys.stderr)
            return 1
        with sync_playwright() as pw:
            browser = pw.chromium.launch(executable_path=args.chromium, args=["--no-sandbox", "--disable-gpu"])
            page = browser.new_page(viewport={"width": 1500, "height": 1100})
            page.goto(f"http://127.0.0.1:{port}/", wait_until="networkidle")
            page.get_by_role("tab", name="Progress").click()
            plot = page.locator("#progress-plot img")
            plot.wait_for(state="visible", timeout=120_000)
            box = plot.bounding_box()
            errors = page.locator(".shiny-output-error:visible").count()
            page.screenshot(path=args.out, full_page=True)
            browser.close()
        if errors or not box or box["width"] < 200 or box["height"] < 100:
            print(f"plannerarena_check: no progress plot ({errors} errors on the page, plot box {box})",
                  file=sys.stderr)
            return 1
        print(f"plannerarena_check: Planner Arena drew the progress plot ({box['width']:.0f} x "
              f"{box['height']:.0f} px); wrote {args.out}")
        return 0
    finally:
        server.terminate()
        server.wait(timeout=10)


if __name__ == "__main__":
    raise SystemExit(main())
