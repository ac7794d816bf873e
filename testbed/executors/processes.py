"""Tasks run in local worker processes (``concurrent.futures``), one BLAS thread each."""

from __future__ import annotations

import os
from concurrent.futures import FIRST_COMPLETED, ProcessPoolExecutor, wait

from testbed.executors.executor import Executor

_THREAD_VARIABLES = ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS")


def _one_blas_thread() -> None:
    """Worker initialiser: W processes times T BLAS threads would oversubscribe the cores."""
    for variable in _THREAD_VARIABLES:
        os.environ[variable] = "1"
    try:
        from threadpoolctl import threadpool_limits

        threadpool_limits(1)
    except ImportError:
        pass


class ProcessExecutor(Executor):
    """A pool of worker processes, started on first use and kept until :meth:`close`.

    Args:
        workers: Number of processes; None uses ``os.cpu_count()``.
    """

    def __init__(self, workers: int | None = None):
        self.workers = workers or os.cpu_count() or 1
        self._pool = None

    def map(self, fn, tasks, on_done=None):
        if self._pool is None:
            self._pool = ProcessPoolExecutor(self.workers, initializer=_one_blas_thread)
        futures = {self._pool.submit(fn, task): index for index, task in enumerate(tasks)}
        results = [None] * len(futures)
        pending = set(futures)
        while pending:
            done, pending = wait(pending, return_when=FIRST_COMPLETED)
            for future in done:
                index = futures[future]
                results[index] = future.result()
                if on_done is not None:
                    on_done(index)
        return results

    def close(self) -> None:
        if self._pool is not None:
            self._pool.shutdown()
            self._pool = None
