"""Atomic output files: a reader sees the old file or the whole new one, never a part of it.

Every file planarmp writes (JSON results, figures, animations, CSV tables) goes through
`atomic_output`: the data goes to a temporary file beside the target, which then replaces it in
one rename.  The file gets the permissions a plain `open()` would give (0666 less the user's
umask), not mkstemp's private 0600, so results copied to a shared folder stay readable.
"""
from __future__ import annotations

import csv
import json
import os
import tempfile
from contextlib import contextmanager
from typing import Iterator


def _umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask


@contextmanager
def atomic_output(path: str) -> Iterator[str]:
    """Yield a temporary path beside `path` (same extension); on success it replaces `path`,
    on an exception it is removed and `path` is left as it was."""
    d = os.path.dirname(os.path.abspath(path))
    os.makedirs(d, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=d, prefix=".planarmp-", suffix=os.path.splitext(path)[1])
    os.close(fd)
    try:
        yield tmp
        os.chmod(tmp, 0o666 & ~_umask())
        os.replace(tmp, path)
    finally:
        if os.path.exists(tmp):
            os.remove(tmp)


def write_text(path: str, text: str) -> None:
    with atomic_output(path) as tmp, open(tmp, "w") as f:
        f.write(text)


def write_json(path: str, data, indent: int | None = 1) -> None:
    with atomic_output(path) as tmp, open(tmp, "w") as f:
        json.dump(data, f, indent=indent)


def write_csv(path: str, fieldnames, rows, **kw) -> None:
    with atomic_output(path) as tmp, open(tmp, "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=list(fieldnames), **kw)
        w.writeheader()
        w.writerows(rows)
