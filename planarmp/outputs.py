"""Atomic output files: a reader sees the old file or the whole new one, never a part of it.

Every file planarmp writes (JSON results, figures, animations, CSV tables) goes through
`atomic_output`: the data goes to a temporary file beside the target, which then replaces it in
one rename.  The file gets the permissions a plain `open()` would give (0666 less the user's
umask), not mkstemp's private 0600, so results copied to a shared folder stay readable.
"""
from __future__ import annotations

import csv
import os
import tempfile
from contextlib import contextmanager
from typing import Iterator

from . import jsonable
from .errors import OutputError


def _umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask


@contextmanager
def atomic_output(path: str) -> Iterator[str]:
    """Yield a temporary path beside `path` (same extension); on success it replaces `path`,
    on an exception it is removed and `path` is left as it was."""
    tmp = _temporary(path)
    try:
        try:
            yield tmp
            os.chmod(tmp, 0o666 & ~_umask())
            os.replace(tmp, path)
        except OSError as exc:
            raise OutputError(f"cannot write {path}: {exc.strerror or exc}") from None
    finally:
        if os.path.exists(tmp):
            os.remove(tmp)


def _temporary(path: str) -> str:
    """A new empty temporary file beside `path`; OutputError when it cannot be made."""
    try:
        d = os.path.dirname(os.path.abspath(path))
        os.makedirs(d, exist_ok=True)
        fd, tmp = tempfile.mkstemp(dir=d, prefix=".planarmp-", suffix=os.path.splitext(path)[1])
        os.close(fd)
        return tmp
    except OSError as exc:
        raise OutputError(f"cannot create {path}: {exc.strerror or exc}") from None


def write_text(path: str, text: str) -> None:
    with atomic_output(path) as tmp, open(tmp, "w") as f:
        f.write(text)


def write_json(path: str, data, indent: int | None = 1) -> None:
    with atomic_output(path) as tmp, open(tmp, "w") as f:
        jsonable.dump(data, f, indent=indent)


def write_csv(path: str, fieldnames, rows, **kw) -> None:
    with atomic_output(path) as tmp, open(tmp, "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=list(fieldnames), **kw)
        w.writeheader()
        w.writerows(rows)


#: output kinds -> the extensions planarmp writes
OUTPUT_SUFFIXES = {"json": (".json",), "scenario": (".toml",), "map": (".map", ".npy", ".txt"),
                   "plot": (".png", ".pdf", ".svg", ".jpg", ".jpeg"),
                   "animation": (".mp4", ".gif"), "trajectory": (".csv",)}


def output_problem(path: str, kind: str) -> str | None:
    """Why `path` cannot take an output of `kind` (see OUTPUT_SUFFIXES), or None: a known
    suffix, not a directory, and a writable directory to hold it (existing, or creatable
    under an existing writable one with no file in the way)."""
    suffixes = OUTPUT_SUFFIXES[kind]
    ext = os.path.splitext(path)[1].lower()
    if ext not in suffixes:
        return f"{path}: unknown {kind} format {ext or '(no suffix)'!r} (use {', '.join(suffixes)})"
    if os.path.isdir(path):
        return f"{path}: is a directory"
    if os.path.exists(path) and not os.access(path, os.W_OK):
        return f"{path}: not writable"
    return _place_problem(path, os.path.dirname(os.path.abspath(path)))


def output_dir_problem(path: str) -> str | None:
    """Why `path` cannot be an output directory (a file in the way, or not writable), or None."""
    if os.path.exists(path) and not os.path.isdir(path):
        return f"{path}: is a file, not a directory"
    return _place_problem(path, os.path.abspath(path))


def _place_problem(path: str, d: str) -> str | None:
    """Why `path` cannot be made at directory d: its nearest existing ancestor must be a
    writable directory (no file in the way); None when it can."""
    while not os.path.exists(d):
        d = os.path.dirname(d)
    if not os.path.isdir(d):
        return f"{path}: {d} is a file, not a directory"
    if not os.access(d, os.W_OK | os.X_OK):
        return f"{path}: cannot write in {d}"
    return None


class OutputSet:
    """All of a command's output files, or none: each is written to a temporary file beside its
    target (`tmp`), and the targets are replaced only when the block ends without an error;
    on an error (Ctrl-C included) every temporary file is removed."""

    def __init__(self):
        self._tmps: dict[str, str] = {}  # temporary -> target

    def tmp(self, target: str) -> str:
        tmp = _temporary(target)
        self._tmps[tmp] = target
        return tmp

    def retarget(self, tmp: str, written: str) -> str:
        """The file written for `tmp` is `written` (e.g. a GIF beside an MP4 that could not be
        encoded): commit that one under the target's name with written's suffix."""
        target = self._tmps.pop(tmp)
        if os.path.exists(tmp) and tmp != written:
            os.remove(tmp)
        final = os.path.splitext(target)[0] + os.path.splitext(written)[1]
        self._tmps[written] = final
        return final

    def __enter__(self) -> "OutputSet":
        return self

    def __exit__(self, exc_type, exc, tb) -> None:
        try:
            if exc_type is None:
                for tmp, target in self._tmps.items():
                    try:
                        os.chmod(tmp, 0o666 & ~_umask())
                        os.replace(tmp, target)
                    except OSError as e:
                        raise OutputError(f"cannot write {target}: {e.strerror or e}") from None
            elif issubclass(exc_type, OSError) and not issubclass(exc_type, OutputError):
                raise OutputError(f"cannot write an output file: {exc.strerror or exc}") from None
        finally:
            for tmp in self._tmps:
                if os.path.exists(tmp):
                    os.remove(tmp)
