"""Tasks run one after the other in this process."""

from __future__ import annotations

from testbed.executors.executor import Executor


class SerialExecutor(Executor):
    """The reference executor: every other one must reproduce its results exactly."""

    workers = 1

    def map(self, fn, tasks, on_done=None):
        results = []
        for index, task in enumerate(tasks):
            results.append(fn(task))
            if on_done is not None:
                on_done(index)
        return results
