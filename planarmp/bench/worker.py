"""`python -m planarmp.bench.worker`: run one trial (JSON on stdin), print its record (JSON)."""
import sys

from .. import jsonable
from .trial import Trial, run_one


def main() -> int:
    rec = run_one(Trial.from_json(sys.stdin.read()))
    print(jsonable.dumps(rec), flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
