"""
A Dask worker preload for the cluster tests: holds the worker at one moment and says so.

``dask worker --preload tests/dask_stall.py`` with ``USV_DASK_STALL`` set to

- ``broadcast``: when the scheduler pushes scattered data to this worker (``update_data``, the
  payload broadcast), the worker writes the marker file and waits ``USV_DASK_STALL_S`` before
  it takes the data (the event loop stays free: heartbeats go on);
- ``task``: at the start of each run (``usv_sim.lab.cluster.runs.execute``, in the task's thread),
  the marker, then the wait, then the run;
- ``between``: when a run task has finished (its transition from executing to memory), the
  marker, then the wait with the worker's event loop held, before it reports the result or
  starts another task.

The test kills the worker's host as soon as the marker file (``USV_DASK_STALL_MARK``) exists:
a worker lost at that moment. Only the tests use this; nothing of the project imports it.
"""

import asyncio
import os
import time

from distributed.diagnostics.plugin import WorkerPlugin

MOMENT = os.environ.get('USV_DASK_STALL', '')
MARK = os.environ.get('USV_DASK_STALL_MARK', '')
STALL_S = float(os.environ.get('USV_DASK_STALL_S', '30'))


def _mark(what):
    with open(MARK, 'a', encoding='utf-8') as f:
        f.write(what + '\n')


class _Between(WorkerPlugin):
    def transition(self, key, start, finish, **kwargs):
        if str(key).startswith('usv-runs') and start == 'executing' and finish == 'memory':
            _mark(f'between {key}')
            time.sleep(STALL_S)


def dask_setup(worker):
    """Install the stall of ``USV_DASK_STALL`` into this worker."""
    if MOMENT == 'broadcast':
        update = worker.handlers['update_data']

        async def stalled_update(*args, **kwargs):
            _mark('broadcast')
            await asyncio.sleep(STALL_S)
            return update(*args, **kwargs)
        worker.handlers['update_data'] = stalled_update
    elif MOMENT == 'task':
        from usv_sim.lab.cluster import runs

        execute = runs.execute

        def stalled_execute(payload, spec):
            _mark(f'task {spec}')
            time.sleep(STALL_S)
            return execute(payload, spec)
        runs.execute = stalled_execute
    elif MOMENT == 'between':
        worker.plugins['usv-stall'] = _Between()
    elif MOMENT:
        raise ValueError(f'USV_DASK_STALL: unknown moment {MOMENT!r}')
