"""The JSON-lines results file: appended as each trial finishes, read back for --resume.

Every line read back is checked field by field (`record_problem`); a damaged line (cut short,
binary garbage, a field missing or of the wrong type) is never counted as a finished run: the
caller reports it and its trial runs again.
"""
from __future__ import annotations

import json
import math
import os

from .. import jsonable, outputs

_NUM = (int, float)
#: numeric fields that are NaN when unknown (a failed run's length, a crashed trial's times)
_NAN_FIELDS = ("time_s", "path_length", "load_s", "wall_s")
#: field -> accepted types (None: null allowed), for every record a trial writes
_TYPES: dict[str, tuple] = {
    "key": (str,), "scenario": (str,), "goal_index": (int,), "planner": (str,), "params": (dict,),
    "run": (int,), "seed": (int,), "status": (str,), "success": (bool,), "reason": (str,),
    "time_s": _NUM, "path_length": _NUM, "collision_checks": (int, None), "motion_checks": (int, None),
    "nodes": (int, None), "switches": (int, None), "load_s": _NUM, "wall_s": _NUM, "host": (str,),
}
STATUSES = ("exact", "failed", "error", "timeout", "crash")


#: fields added after the first records were written: optional, but typed when present
_OPTIONAL: dict[str, tuple] = {"cusps": (int, None), "path": (dict, None), "warm_run": (bool, None),
                                "progress": (list, None)}


def record_problem(rec) -> str | None:
    """Why `rec` is not a usable run record, or None when it is."""
    if not isinstance(rec, dict):
        return f"a JSON {type(rec).__name__}, not an object"
    for name, types in _OPTIONAL.items():
        v = rec.get(name)
        kinds = tuple(t for t in types if t is not None)
        if v is not None and ((isinstance(v, bool) and bool not in kinds) or not isinstance(v, kinds)):
            return f"field {name!r} is {type(v).__name__} {str(v)[:40]!r}"
    for name, types in _TYPES.items():
        if name not in rec:
            return f"field {name!r} missing"
        v = rec[name]
        if v is None and None in types:
            continue
        kinds = tuple(t for t in types if t is not None)
        if isinstance(v, bool) and bool not in kinds or not isinstance(v, kinds):
            return f"field {name!r} is {type(v).__name__} {str(v)[:40]!r}"
    if isinstance(rec.get("path"), dict) and (why := _path_problem(rec["path"])) is not None:
        return why
    if rec["status"] not in STATUSES:
        return f"status {rec['status']!r} unknown"
    if rec["success"] != (rec["status"] == "exact"):
        return "success and status disagree"
    if rec["success"] and not (math.isfinite(rec["time_s"]) and math.isfinite(rec["path_length"])):
        return "a success without a finite time and length"
    return None


def _path_problem(path: dict) -> str | None:
    """Why a recorded path is unusable: its states must be a non-empty list of equal-length
    lists of numbers."""
    Q = path.get("states")
    if not isinstance(Q, list) or not Q or not all(isinstance(q, list) and q for q in Q):
        return "field 'path' has no states"
    n = len(Q[0])
    if any(len(q) != n or not all(isinstance(x, _NUM) and not isinstance(x, bool) for x in q) for q in Q):
        return "field 'path' has malformed states"
    return None


class RunStore:
    def __init__(self, path: str):
        self.path = path

    def exists(self) -> bool:
        return os.path.exists(self.path) and os.path.getsize(self.path) > 0

    def scan(self) -> tuple[list[dict], list[tuple[int, str]]]:
        """(usable records, first per key; [(line number, why), ...] of the damaged lines)."""
        if not os.path.exists(self.path):
            return [], []
        out, bad, seen = [], [], set()
        with open(self.path, "rb") as f:
            for no, raw in enumerate(f, 1):
                if not raw.strip():
                    continue
                try:
                    rec = from_json(json.loads(raw.decode("utf-8")))
                except (UnicodeDecodeError, ValueError):
                    bad.append((no, "not a JSON line" if raw.endswith(b"\n") else "cut short"))
                    continue
                why = record_problem(rec)
                if why is not None:
                    bad.append((no, why))
                elif rec["key"] not in seen:
                    seen.add(rec["key"])
                    out.append(rec)
        return out, bad

    def load(self) -> list[dict]:
        """Every usable record (first per key: a key is never counted twice)."""
        return self.scan()[0]

    def repair(self) -> list[tuple[int, str]]:
        """Rewrite the file with its usable records only (atomically); returns the damaged lines
        it dropped, so that their trials run again."""
        if not self.exists():
            return []
        good, bad = self.scan()
        with open(self.path, "rb") as f:
            ends_cleanly = f.read().endswith(b"\n")
        if bad or not ends_cleanly:
            outputs.write_text(self.path, "".join(_line(r) for r in good))
        return bad

    def append(self, rec: dict) -> None:
        with open(self.path, "a") as f:
            f.write(_line(rec))
            f.flush()
            os.fsync(f.fileno())


def _line(rec: dict) -> str:
    return jsonable.dumps(rec, sort_keys=True) + "\n"  # NaN as null (strict JSON)


def from_json(rec):
    """A record as read from JSON: the numeric fields a run may leave unknown (null) as NaN,
    as the trial made them."""
    if isinstance(rec, dict):
        for name in _NAN_FIELDS:
            if name in rec and rec[name] is None:
                rec[name] = math.nan
    return rec
