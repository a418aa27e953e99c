"""Where runs execute: this process, forked local processes, or the workers of a Dask cluster."""

import hashlib
import multiprocessing
import os
import re
import sys
from typing import Dict, Iterator, List, Optional, Sequence
import uuid

from usv_sim.lab.cluster.runs import chunks, execute, Payload, Result, run_chunk, RunSpec

CONNECT_TIMEOUT_S = 10.0
"""How long ``--scheduler`` waits for the scheduler to answer and for a first worker [s]."""
SCATTER_TRIES = 5
"""How often a payload's broadcast is tried when a worker is lost during it."""


ADDRESS = re.compile(r'^([a-z]+://)?(\[[0-9a-fA-F:.]+\]|[^\s:/\[\]]+):\d{1,5}$')
"""A scheduler address: ``[scheme://]host:port`` (an IPv6 host in brackets)."""


class ClusterError(RuntimeError):
    """A cluster that cannot be used (unreachable, no workers, other code); one line."""


_CODE_PACKAGES = ('usv_guidance', 'usv_msgs_py', 'usv_planner', 'usv_sim')


def code_fingerprint() -> str:
    """
    Return a digest of the project's Python sources and numpy's version in this process.

    A worker whose digest differs from the client's would not give the same numbers: the
    batch refuses it instead of mixing results.
    """
    import importlib

    import numpy
    h = hashlib.sha256(numpy.__version__.encode())
    for name in _CODE_PACKAGES:
        root = os.path.dirname(importlib.import_module(name).__file__)
        for folder, dirs, files in sorted(os.walk(root)):
            dirs[:] = sorted(d for d in dirs if d != '__pycache__')
            for f in sorted(files):
                if f.endswith('.py'):
                    rel = os.path.relpath(os.path.join(folder, f), root)
                    h.update(f'{name}/{rel}'.encode())
                    with open(os.path.join(folder, f), 'rb') as fh:
                        h.update(fh.read())
    return h.hexdigest()[:16]


_FORK_PAYLOADS: Sequence[Payload] = ()
_FORK_SPECS: Sequence[RunSpec] = ()


def _fork_one(i: int) -> Result:
    spec = _FORK_SPECS[i]
    return (i, *execute(_FORK_PAYLOADS[spec.scenario], spec))


class LocalExecutor:
    """Runs in this process (``jobs`` 1) or in ``jobs`` forked processes, a run per task."""

    def __init__(self, jobs: int) -> None:
        """Use ``jobs`` processes (1: this one)."""
        self.jobs = max(1, jobs)

    @property
    def workers(self) -> int:
        """Return the number of processes runs execute in."""
        return self.jobs

    def describe(self) -> str:
        """Return where the runs execute, for logs."""
        return f'{self.jobs} local process(es)'

    def run(self, payloads: Sequence[Payload], specs: Sequence[RunSpec]) -> Iterator[Result]:
        """Yield (index, row, arrays) of every spec, in the order they finish."""
        global _FORK_PAYLOADS, _FORK_SPECS
        if self.jobs <= 1 or len(specs) <= 1:
            for i, spec in enumerate(specs):
                yield (i, *execute(payloads[spec.scenario], spec))
            return
        _FORK_PAYLOADS, _FORK_SPECS = payloads, specs  # the forks inherit them
        try:
            with multiprocessing.get_context('fork').Pool(min(self.jobs, len(specs))) as pool:
                yield from pool.imap_unordered(_fork_one, range(len(specs)))
        finally:
            _FORK_PAYLOADS, _FORK_SPECS = (), ()

    def close(self) -> None:
        """Nothing to release."""


class DaskExecutor:
    """
    Runs on a Dask distributed cluster: chunks of runs as tasks, payloads sent once per worker.

    Each scenario's payload is scattered to every worker (``broadcast``) once per executor,
    and tasks refer to it; a worker that joins later fetches it from a peer. A worker that
    dies costs its tasks only: the scheduler runs them again elsewhere (Dask's
    ``allowed-failures``, 3 by default, bounds how often one task may take a worker down).
    A worker lost during the broadcast itself breaks the scheduler's connection to it and
    fails the whole ``scatter`` (``CommClosedError``): the broadcast is then made again to the
    workers there are (:data:`SCATTER_TRIES` times), so that loss too costs nothing but time.
    The broadcast does not stay on every worker: Dask's active memory manager drops the
    replicas nothing waits on, and losing the worker with the last one makes the scheduler
    forget the payload and cancel the chunks that need it; those are sent again with the
    payloads broadcast again (:meth:`run`).
    A worker lost while the client asks for the workers' code digests is left out of the check.
    """

    def __init__(self, address: str, timeout_s: Optional[float] = None) -> None:
        """
        Connect to the scheduler at ``address`` and check its workers.

        :raises ClusterError: Dask missing, the scheduler unreachable, no worker within
            ``timeout_s`` (default :data:`CONNECT_TIMEOUT_S`, read when called), or a worker
            running other code than this client.
        """
        if timeout_s is None:
            timeout_s = CONNECT_TIMEOUT_S
        try:
            from distributed import Client
        except ImportError:
            raise ClusterError('--scheduler needs dask[distributed] (pip install '
                               "'dask[distributed]')") from None
        self.address = address
        if not ADDRESS.match(address):
            raise ClusterError(f'not a scheduler address: {address!r} (expected '
                               'tcp://HOST:PORT, tls://HOST:PORT or HOST:PORT)')
        try:
            self.client = Client(address, timeout=f'{timeout_s}s', set_as_default=False)
        except Exception as exc:  # noqa: B902 - OSError, TimeoutError, ValueError (address)
            raise ClusterError(f'cannot reach the Dask scheduler at {address}: '
                               f'{str(exc).splitlines()[0] if str(exc) else type(exc).__name__}'
                               ) from None
        try:
            self.client.wait_for_workers(1, timeout=timeout_s)
        except Exception:  # noqa: B902 - TimeoutError
            self.client.close()
            raise ClusterError(f'the Dask scheduler at {address} has no worker '
                               f'(waited {timeout_s:.0f} s)') from None
        mine = code_fingerprint()
        # on_error='return': a worker lost meanwhile answers with its error, not a digest.
        theirs = self.client.run(code_fingerprint, on_error='return')
        other = sorted(w for w, fp in theirs.items() if isinstance(fp, str) and fp != mine)
        if other:
            self.client.close()
            raise ClusterError(f'worker {other[0]} runs other code or numpy than this client '
                               f'(fingerprint {theirs[other[0]]} != {mine}): install the '
                               'same version on every worker')
        self._scattered: Dict[str, object] = {}
        self._token = uuid.uuid4().hex[:8]
        self._n = 0

    @property
    def workers(self) -> int:
        """Return the number of workers connected now."""
        return max(1, len(self.client.scheduler_info(n_workers=-1)['workers']))

    def describe(self) -> str:
        """Return where the runs execute, for logs."""
        return f'Dask scheduler {self.address} ({self.workers} worker(s))'

    def _payloads(self, payloads: Sequence[Payload]) -> List[object]:
        """Return the payloads' futures, each broadcast once per generation."""
        out = []
        for p in payloads:
            if p.key not in self._scattered:
                self._scattered[p.key] = self._broadcast(p)
            out.append(self._scattered[p.key])
        return out

    def _broadcast(self, payload: Payload) -> object:
        """Scatter one payload to every worker, again if a worker is lost during it."""
        for attempt in range(1, SCATTER_TRIES + 1):
            try:
                return self.client.scatter(payload, broadcast=True, hash=False)
            except (OSError, TimeoutError) as exc:  # CommClosedError is an OSError
                if attempt == SCATTER_TRIES:
                    raise ClusterError(f'the broadcast of a scenario failed {attempt} times, '
                                       f'last: {type(exc).__name__}: {exc}') from None
                print(f'usv-batch: a worker was lost during the broadcast of a scenario '
                      f'({type(exc).__name__}); broadcasting again (try {attempt + 1} of '
                      f'{SCATTER_TRIES})', file=sys.stderr)
                try:
                    self.client.wait_for_workers(1, timeout=CONNECT_TIMEOUT_S)
                except Exception:  # noqa: B902 - TimeoutError
                    raise ClusterError(f'the Dask scheduler at {self.address} lost every '
                                       'worker') from None
        raise AssertionError('unreachable')

    def _submit(self, remote: List[object], chunk) -> object:
        self._n += 1
        return self.client.submit(run_chunk, remote, chunk, pure=False,
                                  key=f'usv-runs-{self._token}-{self._n}')

    def run(self, payloads: Sequence[Payload], specs: Sequence[RunSpec]) -> Iterator[Result]:
        """
        Yield (index, row, arrays) of every spec, a chunk at a time as chunks finish.

        A chunk cancelled by the scheduler (its payload forgotten: Dask's active memory
        manager keeps one replica of a broadcast while nothing waits on the others, and the
        worker holding it may be the one lost) is sent again with its payloads broadcast
        again, at most :data:`SCATTER_TRIES` times per chunk.
        """
        from distributed import as_completed
        from distributed.client import FutureCancelledError

        remote, generation = self._payloads(payloads), 0
        pending = {}
        for chunk in chunks(specs, self.workers):
            pending[self._submit(remote, chunk)] = (chunk, 1, generation)
        done = as_completed(list(pending), loop=self.client.loop)
        try:
            for fut in done:
                chunk, attempt, sent_with = pending.pop(fut)
                try:
                    results = fut.result()
                except FutureCancelledError as exc:
                    if attempt == SCATTER_TRIES:
                        raise ClusterError(f'a chunk of runs was cancelled {attempt} times, '
                                           f'last: {exc}') from None
                    print(f'usv-batch: {exc} (a worker holding its scenario was lost); '
                          f'sending it again (try {attempt + 1} of {SCATTER_TRIES})',
                          file=sys.stderr)
                    if sent_with == generation:  # the first chunk to see this loss
                        self._scattered.clear()  # the scheduler may have forgotten any
                        remote, generation = self._payloads(payloads), generation + 1
                    again = self._submit(remote, chunk)
                    pending[again] = (chunk, attempt + 1, generation)
                    done.add(again)
                    continue
                yield from results
                fut.release()
        finally:
            self.client.cancel([f for f in pending if not f.done()])

    def close(self) -> None:
        """Close the connection (the cluster keeps running)."""
        self.client.close()


def make_executor(jobs: int, scheduler: Optional[str]):
    """Return a :class:`DaskExecutor` on ``scheduler`` if given, else a :class:`LocalExecutor`."""
    return DaskExecutor(scheduler) if scheduler else LocalExecutor(jobs)
