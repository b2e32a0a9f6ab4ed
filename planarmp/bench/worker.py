"""`python -m planarmp.bench.worker`: run one trial (JSON on stdin), print its record (JSON)."""
import json
import math
import sys

from .trial import Trial, run_one


def main() -> int:
    rec = run_one(Trial.from_json(sys.stdin.read()))
    print(json.dumps(rec, default=lambda v: None if isinstance(v, float) and math.isnan(v) else str(v)), flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
