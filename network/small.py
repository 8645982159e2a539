"""Predicates and constructors for the small arrays of a batch (tens to hundreds of entries),
where numpy's Python-level wrappers (``ndarray.any``/``all``, ``np.full``) cost more than the work:
the same results in one C call."""
from __future__ import annotations

import numpy as np

nz = np.count_nonzero  # truthy exactly when ``a.any()``


def every(a: np.ndarray) -> bool:
    """``a.all()``."""
    return nz(a) == a.size


def full(n: int, value, dtype=None) -> np.ndarray:
    """``np.full(n, value, dtype)`` (dtype: that of ``value`` by default)."""
    a = np.empty(n, np.asarray(value).dtype if dtype is None else dtype)
    a.fill(value)
    return a
