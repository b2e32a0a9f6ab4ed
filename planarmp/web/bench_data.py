"""`planarmp bench` output directories for the web app, read-only.

Only the directories given to `planarmp serve --bench` (and those below them, a few levels
deep) are read, and in them only the files `planarmp bench` writes by fixed names
(`runs.jsonl`, `scenarios.json`): a directory is asked for by its number in the listing, a
run by its number in the directory, so no request names a path."""
from __future__ import annotations

import functools
import json
import os
from dataclasses import dataclass
from typing import Any

from ..bench.command import SCENARIOS_FILE
from ..bench.store import RunStore

#: how deep below a --bench directory result directories are looked for
MAX_DEPTH = 3
#: fields a run listing keeps (the path is sent on request, one run at a time)
LIST_FIELDS = ("scenario", "goal_index", "planner", "params", "run", "seed", "status", "success", "reason",
               "time_s", "path_length", "collision_checks", "motion_checks", "nodes", "cusps")


@dataclass(frozen=True)
class BenchDir:
    label: str   # as shown: the --bench directory's name, then the path below it
    path: str    # absolute


def find_dirs(roots: list[str]) -> list[BenchDir]:
    """Every directory holding a runs.jsonl at or below the given roots (sorted, no duplicates)."""
    out: dict[str, BenchDir] = {}
    for root in roots:
        root = os.path.realpath(root)
        base = os.path.basename(root.rstrip(os.sep)) or root
        for here, dirs, files in os.walk(root):
            depth = os.path.relpath(here, root).count(os.sep) + (here != root)
            if depth >= MAX_DEPTH:
                dirs[:] = []
            dirs.sort()
            if "runs.jsonl" in files and here not in out:
                rel = os.path.relpath(here, root)
                out[here] = BenchDir(base if rel == "." else f"{base}/{rel}", here)
    return sorted(out.values(), key=lambda d: d.label)


def _scan(d: BenchDir) -> tuple[list[dict], int]:
    """The directory's usable records and how many lines were damaged, read once per version of
    its runs.jsonl (its size and modification time)."""
    path = os.path.join(d.path, "runs.jsonl")
    try:
        st = os.stat(path)
    except OSError:
        return [], 0
    return _scan_version(path, st.st_size, st.st_mtime_ns)


@functools.lru_cache(maxsize=4)
def _scan_version(path: str, size: int, mtime_ns: int) -> tuple[list[dict], int]:
    records, bad = RunStore(path).scan()
    return records, len(bad)


def runs_page(d: BenchDir, offset: int, limit: int | None) -> dict[str, Any]:
    """Records offset .. offset + limit of the listing (listing fields and `has_path`), the
    total and the next page's offset (None after the last)."""
    records, bad = _scan(d)
    end = len(records) if limit is None else min(len(records), offset + limit)
    runs = []
    for i in range(offset, end):
        r = records[i]
        row = {k: r.get(k) for k in LIST_FIELDS}
        row["index"], row["has_path"] = i, isinstance(r.get("path"), dict)
        runs.append(row)
    return {"label": d.label, "runs": runs, "total": len(records), "offset": offset,
            "next": end if end < len(records) else None, "damaged_lines": bad}


def run_record(d: BenchDir, index: int) -> dict:
    """Record number `index` (as `runs_page` numbers them), path included."""
    records, _ = _scan(d)
    if not 0 <= index < len(records):
        raise IndexError(f"run {index} out of range ({len(records)} runs)")
    return records[index]


def scenario_text(d: BenchDir, name: str) -> str | None:
    """The TOML text the sweep ran for scenario `name`, from the directory's scenarios.json
    (None when the sweep predates it)."""
    try:
        with open(os.path.join(d.path, SCENARIOS_FILE), encoding="utf-8") as f:
            texts = json.load(f)
    except (OSError, ValueError):
        return None
    v = texts.get(name) if isinstance(texts, dict) else None
    return v if isinstance(v, str) else None
