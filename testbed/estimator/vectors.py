"""The cross product of batches of 3-vectors, for the estimator's hot paths, in both layouts the
estimator batches in: components last (..., 3) and components first (3, ...).

``numpy.cross`` moves and checks axes on every call (about 10 µs before any arithmetic); the
estimator calls it thousands of times per fit on batches of a few poses, where that overhead is
most of its cost. This is the same product, written out component by component, broadcasting as
NumPy does.
"""

from __future__ import annotations

import numpy as np


def cross(a, b) -> np.ndarray:
    """a × b over the last axis (length 3) of two broadcasting arrays."""
    a = np.asarray(a, dtype=float)
    b = np.asarray(b, dtype=float)
    a0, a1, a2 = a[..., 0], a[..., 1], a[..., 2]
    b0, b1, b2 = b[..., 0], b[..., 1], b[..., 2]
    return np.stack([a1 * b2 - a2 * b1, a2 * b0 - a0 * b2, a0 * b1 - a1 * b0], axis=-1)


def cross_components_first(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """a × b over the first axis (length 3) of two broadcasting arrays laid out (3, ...)."""
    return np.stack((a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2],
                     a[0] * b[1] - a[1] * b[0]))
