"""The JSON-lines results file: appended as each trial finishes, read back for --resume."""
from __future__ import annotations

import json
import os


class RunStore:
    def __init__(self, path: str):
        self.path = path

    def exists(self) -> bool:
        return os.path.exists(self.path) and os.path.getsize(self.path) > 0

    def load(self) -> list[dict]:
        """Every complete record; a line cut short by an interruption is ignored (it reruns).
        The first record per key wins, so a key is never counted twice."""
        if not os.path.exists(self.path):
            return []
        out, seen = [], set()
        with open(self.path) as f:
            for line in f:
                try:
                    rec = json.loads(line)
                except json.JSONDecodeError:
                    continue
                if isinstance(rec, dict) and "key" in rec and rec["key"] not in seen:
                    seen.add(rec["key"])
                    out.append(rec)
        return out

    def repair(self) -> None:
        """Drop a trailing partial line so that new records start on a line of their own."""
        if not self.exists():
            return
        with open(self.path, "rb+") as f:
            data = f.read()
            if not data.endswith(b"\n"):
                cut = data.rfind(b"\n") + 1
                f.seek(cut)
                f.truncate()

    def append(self, rec: dict) -> None:
        with open(self.path, "a") as f:
            f.write(json.dumps(rec, sort_keys=True, default=_plain) + "\n")
            f.flush()
            os.fsync(f.fileno())


def _plain(v):
    try:
        return float(v)
    except (TypeError, ValueError):
        return str(v)
