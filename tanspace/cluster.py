"""Where the long work's independent jobs run: dask.distributed. ``make synth`` and
``make report``'s synthesis submit one job per design (its Yosys run and its nextpnr
seeds) to a cluster:

- by default a ``LocalCluster`` of worker processes on this machine, one thread each, as
  many as ``--jobs`` (2, the cores of the machines here): today's parallelism, in
  processes;
- with ``--scheduler tcp://HOST:PORT`` (or ``DASK_SCHEDULER_ADDRESS``) a running
  scheduler and its workers, anywhere: started by hand, ``dask scheduler`` on one host and
  ``dask worker tcp://HOST:8786 --nworkers 1 --nthreads 1`` on each, or on Slurm, PBS or
  LSF by dask-jobqueue. A worker needs this checkout at the same path (a shared file
  system, or a clone at that path): it reads the sources and writes build/synth/ there.
- ``--scheduler threads``: no cluster, a pool of threads in this process.

A job's result is the same wherever it runs (the same tools, the same inputs: the cache
key says so). Ctrl-C or SIGTERM cancels the jobs not yet run and stops the tools below
every worker (tanspace.procs.stop_running, run on each) before the command's one line;
a job whose worker dies is run again on another (dask's own retry, up to its
``allowed-failures``), and past that the command stops with one line naming the job.
"""

from __future__ import annotations

import logging
import os
import uuid
from collections.abc import Callable, Iterator, Sequence
from contextlib import contextmanager
from typing import Any

#: the longest a closing client, or the stop of the workers' tools, may take (seconds):
#: an interrupt's exit does not wait on a scheduler that is slow to answer
CLOSE_S = 10
#: the environment variable dask itself reads for a scheduler's address
SCHEDULER_ENV = "DASK_SCHEDULER_ADDRESS"
#: --scheduler's values that are not an address
LOCAL, THREADS = "local", "threads"
SCHEDULER_HELP = (
    f"where the jobs run: {LOCAL} (a LocalCluster of --jobs worker processes, the default), {THREADS} "
    f"(threads in this process), or a running dask scheduler's tcp://HOST:PORT (default: ${SCHEDULER_ENV} "
    f"if set, else {LOCAL})"
)


class ClusterError(RuntimeError):
    """A job's workers kept dying; one line."""


class SchedulerUnreachable(ClusterError):
    """No scheduler answers at the address given (bad input: exit 2)."""


def choose(scheduler: str | None, default: str = LOCAL) -> str:
    """The scheduler a command uses: ``scheduler``, else the environment's, else ``default``."""
    return scheduler or os.environ.get(SCHEDULER_ENV) or default


@contextmanager
def connect(scheduler: str, workers: int) -> Iterator[Any]:
    """A dask Client: of a LocalCluster of ``workers`` processes (``local``) or of the
    scheduler at ``scheduler``; closed (and the LocalCluster's workers ended) on exit."""
    from distributed import Client, LocalCluster

    if scheduler == LOCAL:
        cluster = LocalCluster(
            n_workers=workers,
            threads_per_worker=1,
            processes=True,
            dashboard_address=None,
            silence_logs=logging.ERROR,
        )
        client = Client(cluster)
    else:
        cluster = None
        refused(scheduler)
        try:
            client = Client(scheduler, timeout="5s")
        except (OSError, TimeoutError, ValueError) as exc:
            raise SchedulerUnreachable(f"--scheduler {scheduler}: no dask scheduler answers there ({exc})") from None
    try:
        yield client
    finally:
        client.close(timeout=CLOSE_S)
        if cluster is not None:
            cluster.close(timeout=CLOSE_S)


def refused(scheduler: str) -> None:
    """Raise SchedulerUnreachable at once when nothing listens at a tcp:// address (dask's
    own Client retries a refused connection until its timeout)."""
    import socket
    from urllib.parse import urlsplit

    try:
        where = urlsplit(scheduler)
        scheme, host, port = where.scheme, where.hostname, where.port
    except ValueError:  # a port that is not a number
        scheme = host = port = None
    if scheme != "tcp" or not host or not port:
        raise SchedulerUnreachable(f"--scheduler {scheduler}: expected tcp://HOST:PORT, {LOCAL} or {THREADS}")
    try:
        socket.create_connection((host, port), timeout=5).close()
    except OSError as exc:
        raise SchedulerUnreachable(f"--scheduler {scheduler}: no dask scheduler answers there ({exc})") from None


def job_key(kind: str, tag: str, i: int) -> str:
    """A job's dask key, ``kind-tag-i``: dask learns how long a kind of job takes by the
    key's prefix (``kind``) and balances the workers by it; keys that each named their
    design made every job a kind of its own, of unknown (0.5 s) length, and 42 nextpnr
    runs stayed queued on one worker while the other idled. The job's name for messages
    is kept apart."""
    return f"{kind}-{tag}-{i}"


def run_jobs(
    client: Any,
    fn: Callable[..., Any],
    jobs: Sequence[tuple],
    names: Sequence[str],
    on_done: Callable[[str, Any], None] | None = None,
) -> list[Any]:
    """``fn(*job)`` for every job on ``client``'s workers; the results in the jobs' order.
    ``on_done(name, result)`` as each finishes. A job that raises raises here (its own
    exception); an interrupt cancels the rest and stops every worker's tools."""
    report = None if on_done is None else (lambda i, result: on_done(names[i], result))
    return start_jobs(client, fn, jobs, names, report).results()


def start_jobs(
    client: Any,
    fn: Callable[..., Any],
    jobs: Sequence[tuple],
    names: Sequence[str],
    on_done: Callable[[int, Any], None] | None = None,
    finish: Callable[[list[Any]], Any] | None = None,
) -> Pending:
    """``fn(*job)`` for every job submitted to ``client`` without waiting (:class:`Pending`)."""
    tag = uuid.uuid4().hex[:8]
    kind = getattr(fn, "__name__", "").strip("<>") or "job"  # a lambda's kind: "lambda"
    futures = [client.submit(fn, *job, key=job_key(kind, tag, i), pure=False) for i, job in enumerate(jobs)]
    return Pending(client, futures, names, on_done, finish)


def collect(
    client: Any,
    futures: Sequence[Any],
    names: Sequence[str],
    on_done: Callable[[int, Any], None] | None = None,
) -> list[Any]:
    """The results of ``futures`` (submitted to ``client``), in their order; ``on_done(i,
    result)`` as the i-th finishes. A job that raises raises here (its own exception); one
    whose workers kept dying is a ClusterError naming it (``names[i]``). On any error, an
    interrupt too, ``futures`` are cancelled and every worker's tools stopped."""
    from distributed import as_completed
    from distributed.scheduler import KilledWorker

    index = {f.key: i for i, f in enumerate(futures)}
    try:
        for fut in as_completed(futures):
            i = index[fut.key]
            try:
                result = fut.result()
            except KilledWorker as exc:
                raise ClusterError(f"{names[i]}: the workers running it kept dying ({exc})") from None
            if on_done:
                on_done(i, result)
        return [f.result() for f in futures]
    except BaseException:
        client.cancel(list(futures), force=True)
        stop_tools(client)
        raise


class Pending:
    """Jobs submitted to a cluster, not yet waited for: ``results()`` waits (as
    :func:`collect`; then ``finish(results)`` if given), ``cancel()`` drops them and stops
    the tools below every worker. The caller works on while the cluster does."""

    def __init__(
        self,
        client: Any,
        futures: Sequence[Any],
        names: Sequence[str],
        on_done: Callable[[int, Any], None] | None = None,
        finish: Callable[[list[Any]], Any] | None = None,
    ) -> None:
        self.client, self.futures, self.names, self.on_done, self.finish = client, futures, names, on_done, finish

    def results(self) -> Any:
        got = collect(self.client, self.futures, self.names, self.on_done)
        return self.finish(got) if self.finish else got

    def cancel(self) -> None:
        self.client.cancel(list(self.futures), force=True)
        stop_tools(self.client)


class Joined:
    """Several :class:`Pending` as one: ``results()`` is ``finish`` of each one's results
    (waited for in turn), ``cancel()`` cancels them all."""

    def __init__(self, parts: Sequence[Pending], finish: Callable[..., Any]) -> None:
        self.parts, self.finish = parts, finish

    def results(self) -> Any:
        return self.finish(*(p.results() for p in self.parts))

    def cancel(self) -> None:
        for p in self.parts:
            p.client.cancel(list(p.futures), force=True)
        if self.parts:
            stop_tools(self.parts[0].client)


class ClientPool:
    """A dask Client as a band's ``submit(fn, *args, **kwargs) -> future`` pool (the shape
    of concurrent.futures' executors): each call a job with a key of its own. Leaving it
    on an error (an interrupt too) cancels its jobs and stops every worker's tools."""

    def __init__(self, client: Any, name: str) -> None:
        import threading

        self.client, self.name, self.futures = client, name, []
        self.tag = uuid.uuid4().hex[:8]
        self.lock = threading.Lock()  # bands submit from several threads: each job's key its own

    @property
    def workers(self) -> int:
        return len(self.client.scheduler_info()["workers"])

    def submit(self, fn: Callable[..., Any], *args: Any, **kwargs: Any) -> Any:
        with self.lock:
            i = len(self.futures)
            self.futures.append(None)
        fut = self.client.submit(fn, *args, key=job_key(self.name, self.tag, i), pure=False, **kwargs)
        self.futures[i] = fut
        return fut

    def __enter__(self) -> ClientPool:
        return self

    def __exit__(self, kind, exc, tb) -> None:
        if kind is not None:
            self.client.cancel([f for f in self.futures if f is not None], force=True)
            stop_tools(self.client)
        self.futures = []


def stop_tools(client: Any) -> None:
    """Stop every tool tanspace started below each of ``client``'s workers (yosys,
    nextpnr, simulators), as an interrupt stops them below tanspace itself."""
    import threading

    from tanspace.procs import stop_running

    def stop() -> None:
        try:
            client.run(stop_running)
        except Exception:
            pass

    # in a thread of its own, waited for at most CLOSE_S: the interrupt's exit stays bounded
    stopper = threading.Thread(target=stop, daemon=True)
    stopper.start()
    stopper.join(CLOSE_S)
