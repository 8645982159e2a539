"""The project's JSON: one writer and one reader, so every file speaks the same dialect.

JSON has no infinity, and the global query's range is infinite. Written: ``+-inf`` as the strings
``"inf"`` and ``"-inf"``, NaN as ``null``, so every file is strict JSON that any reader (``jq``, a
browser) accepts; keys sorted, so the same object gives the same bytes. Read: the same, and the
bare ``Infinity``/``NaN`` tokens of files written before this convention, as floats. Config
fields typed float take ``"inf"`` back as infinity (``experiments.config``).
"""
from __future__ import annotations

import json
import math

#: Separators of canonical one-line rows (results files, hashes of configs).
COMPACT = (",", ":")


def plain(o):
    """``o`` with non-finite floats replaced by the convention above (dicts, lists, tuples walked)."""
    if isinstance(o, float) and not math.isfinite(o):
        return None if math.isnan(o) else ("inf" if o > 0 else "-inf")
    if isinstance(o, dict):
        return {k: plain(v) for k, v in o.items()}
    if isinstance(o, (list, tuple)):
        return [plain(v) for v in o]
    return o


def dumps(obj, *, compact: bool = True, indent: int | None = None) -> str:
    """``obj`` as strict JSON text with sorted keys: one compact line by default; ``compact=False``
    uses ``", "``/``": "`` separators, ``indent`` pretty-prints."""
    separators = COMPACT if compact and indent is None else None
    return json.dumps(plain(obj), sort_keys=True, separators=separators, indent=indent, allow_nan=False)


def loads(text: str | bytes):
    """Parse JSON text written by ``dumps`` (or by older code that wrote bare ``Infinity``)."""
    return json.loads(text)
