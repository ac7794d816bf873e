"""Tasks run on an existing Dask cluster (``dask.distributed``), for users who outgrow one machine.

Start a cluster with ``dask scheduler`` and ``dask worker tcp://host:8786 --nthreads 1`` on each
machine (one thread per worker process: the tasks are numpy-bound), then pass the scheduler
address. ``dask.distributed`` is imported only here, so the rest of the testbed does not need it.
"""

from __future__ import annotations

from testbed.errors import InputError
from testbed.executors.executor import Executor


class DaskExecutor(Executor):
    """Submits tasks to the cluster at ``address`` and gathers them in task order.

    Args:
        address: The scheduler's address.
        timeout_s: How long to wait for the scheduler, in [s].
    """

    def __init__(self, address: str, timeout_s: float = 10.0):
        try:
            from distributed import Client
        except ImportError as exc:  # pragma: no cover - distributed is a declared dependency
            raise InputError("--dask needs the 'distributed' package: pip install distributed") from exc
        try:
            self._client = Client(address, timeout=f"{timeout_s}s")
        except (OSError, TimeoutError) as exc:
            raise InputError(
                f"cannot reach a Dask scheduler at {address}: {exc}; start one with "
                f"'dask scheduler' or check the address"
            ) from exc
        self.workers = max(1, sum(self._client.nthreads().values()))

    def map(self, fn, tasks, on_done=None):
        from distributed import as_completed

        futures = self._client.map(fn, list(tasks), pure=False)
        index = {future.key: i for i, future in enumerate(futures)}
        for future in as_completed(futures):
            if on_done is not None:
                on_done(index[future.key])
        return self._client.gather(futures)

    def close(self) -> None:
        self._client.close()
