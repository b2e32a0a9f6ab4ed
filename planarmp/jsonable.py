"""The one JSON rule for everything planarmp writes (results, bench records, the web app):
strict JSON, numpy values as plain numbers and lists, and a non-finite float (NaN, inf) as
null, which every JSON reader (a browser's JSON.parse, jq) accepts."""
from __future__ import annotations

import json
import math
import operator
from typing import Any


def plain(v: Any) -> Any:
    """`v` with numpy scalars and arrays as Python numbers and lists, tuples as lists, and
    non-finite floats as None, recursively."""
    import numpy as np  # here, not at import: `planarmp --help` loads no numpy
    if isinstance(v, bool) or v is None or isinstance(v, str):
        return v
    if isinstance(v, dict):
        return {str(k): plain(x) for k, x in v.items()}
    if isinstance(v, (list, tuple)):
        return [plain(x) for x in v]
    if isinstance(v, np.ndarray):
        return plain(v.tolist())
    if isinstance(v, np.bool_):
        return bool(v)
    try:
        return operator.index(v)  # ints and numpy integers stay integers
    except TypeError:
        pass
    try:
        f = float(v)
    except (TypeError, ValueError):
        return str(v)
    return f if math.isfinite(f) else None


def dumps(obj: Any, **kw) -> str:
    return json.dumps(plain(obj), allow_nan=False, **kw)


def dump(obj: Any, f, **kw) -> None:
    json.dump(plain(obj), f, allow_nan=False, **kw)
