"""Pin BLAS to one thread so that "per second on one core" means what it says."""

from __future__ import annotations

import os


def pin_one_core() -> None:
    """Limit BLAS/OpenMP pools to one thread (call before numpy does heavy work)."""
    for var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
        os.environ.setdefault(var, "1")
    try:
        from threadpoolctl import threadpool_limits

        threadpool_limits(1)
    except ImportError:  # threadpoolctl comes with scipy's usual installs; without it, env vars
        pass
