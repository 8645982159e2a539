"""Predicates and constructors for the small arrays of a batch (tens to hundreds of entries),
where numpy's Python-level wrappers (``ndarray.any``/``all``, ``np.full``) cost more than the work:
the same results in one C call."""
from __future__ import annotations

import numpy as np

# nz(a): truthy exactly when ``a.any()``; ``np.count_nonzero(a)`` without its Python wrapper (a
# third of the cost at these sizes)
try:
    from numpy._core.multiarray import count_nonzero as nz
except ImportError:  # pragma: no cover - other numpy layouts
    nz = np.count_nonzero


def every(a: np.ndarray) -> bool:
    """``a.all()``."""
    return nz(a) == a.size


def full(n: int, value, dtype=None) -> np.ndarray:
    """``np.full(n, value, dtype)`` (dtype: that of ``value`` by default)."""
    a = np.empty(n, np.asarray(value).dtype if dtype is None else dtype)
    a.fill(value)
    return a


_or = np.logical_or.reduce


def any_rows(a: np.ndarray) -> np.ndarray:
    """``a.any(axis=1)`` for a 2-D bool array, without ``ndarray.any``'s Python wrapper."""
    return _or(a, 1)
