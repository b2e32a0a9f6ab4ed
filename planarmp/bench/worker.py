"""`python -m planarmp.bench.worker`: run one trial (JSON on stdin), print its record (JSON)."""
import sys

from .. import jsonable
from .trial import Trial, run_one


def main() -> int:
    from ..planners.bounded import mark_disposable
    mark_disposable()  # a planner that overruns its limit ends this process; the sweep reports it
    rec = run_one(Trial.from_json(sys.stdin.read()))
    print(jsonable.dumps(rec), flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
