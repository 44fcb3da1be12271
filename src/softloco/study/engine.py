"""Running a study's cases on a ``dask.distributed`` cluster.

By default a :class:`~distributed.LocalCluster` of one single-threaded worker process per core
(the kernels are single-threaded Numba code: one case per core, no GIL contention); an address
``tcp://host:port`` runs the cases on an existing cluster instead (docs/studies.md: Slurm, PBS).
Before any case is submitted the kernels are compiled once in this process (Numba's on-disk
cache), then every worker runs a few-millisecond warm-up that loads the cache (or, with a
node-local ``NUMBA_CACHE_DIR``, compiles it once per host before the other workers of that
host load it).

Each case runs in :func:`execute`, which never raises: a failure comes back as a record with
its error and traceback. The client writes each record as its case finishes; a worker that
dies has its case resubmitted by the scheduler (up to its ``allowed-failures``, then the case
is recorded as failed); Ctrl-C cancels what is queued and leaves every finished case on disk.
"""

import logging
import os
import signal
import socket
import sys
import threading
import time
import traceback
import warnings

from softloco.errors import field_error
from softloco.study.designs import target_values
from softloco.study.spec import StudyError


class StudyInterrupted(Exception):  # noqa: N818 (a stop asked for, not an error)
    """The study was interrupted (Ctrl-C): ``done`` of ``total`` cases are recorded."""

    def __init__(self, done, total):
        super().__init__(f"interrupted: {done} of {total} cases recorded; run the same study "
                         "again to resume")
        self.done, self.total = done, total


def execute(target, values, output):
    """Run one case (``values`` {path: value}) of ``target``, its result file at ``output``;
    returns its outcome {status, metrics, error, traceback, warnings, elapsed_s, worker}."""
    start = time.perf_counter()
    outcome = {"status": "done", "metrics": None, "error": None, "traceback": None}
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        try:
            outcome["metrics"] = target.run(values, output)
        except Exception as error:    # noqa: BLE001 (any failure is the case's result)
            outcome.update(status="failed", error=f"{type(error).__name__}: {error}",
                           traceback=traceback.format_exc())
    outcome["warnings"] = sorted({f"{w.category.__name__}: {w.message}" for w in caught})
    outcome["elapsed_s"] = time.perf_counter() - start
    outcome["worker"] = f"{socket.gethostname()}:{os.getpid()}"
    return outcome


def warm(target, values):
    """A very short run of ``target`` (compiles or loads the kernels; imports what writing a
    result file needs); its metric names."""
    import softloco.io.results  # noqa: F401 (h5py: the first case's file costs no import)

    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return target.warm(values)


def quiet_dask():
    """Keep dask's own logging and warnings off the console (the study prints its own)."""
    for name in ("distributed", "dask", "tornado", "bokeh"):
        logging.getLogger(name).setLevel(logging.CRITICAL)
    warnings.filterwarnings("ignore", module=r"(distributed|dask)(\.|$)")


class Cluster:
    """A dask client for a study: on ``scheduler`` (an address) or on a new LocalCluster of
    ``workers`` single-threaded processes (default: one per core), its workers given
    ``NUMBA_CACHE_DIR = cache_dir`` when set; or the given ``client``. A context
    manager: closes what it started. ``startup_s`` is the time it took to start;
    ``timeout_s`` bounds the connection to ``scheduler``."""

    def __init__(self, scheduler=None, workers=None, cache_dir=None, client=None,
                 timeout_s=20.0):
        self.scheduler, self.workers = scheduler, workers or os.cpu_count() or 1
        self.timeout_s = timeout_s
        self.cache_dir, self.client, self.cluster = cache_dir, client, None
        self.owned = client is None
        self.startup_s = 0.0

    def __enter__(self):
        if self.client is not None:
            return self
        quiet_dask()
        from distributed import Client, LocalCluster

        start = time.perf_counter()
        if self.scheduler:
            try:
                self.client = Client(self.scheduler, timeout=self.timeout_s)
            except (OSError, TimeoutError, ValueError) as error:
                raise field_error(StudyError, "scheduler", self.scheduler,
                                  f"cannot connect to a dask scheduler there ({error})") from None
        else:
            env = {"NUMBA_CACHE_DIR": str(self.cache_dir)} if self.cache_dir else {}
            # the worker processes start with Ctrl-C ignored (they inherit it): the client
            # alone handles it, cancelling their cases
            main = threading.current_thread() is threading.main_thread()
            previous = signal.signal(signal.SIGINT, signal.SIG_IGN) if main else None
            try:
                self.cluster = LocalCluster(n_workers=self.workers, threads_per_worker=1,
                                            processes=True, dashboard_address=None,
                                            silence_logs=logging.CRITICAL, env=env)
            finally:
                if main:
                    signal.signal(signal.SIGINT, previous)
            self.client = Client(self.cluster)
        self.startup_s = time.perf_counter() - start
        return self

    def __exit__(self, *exc):
        if self.owned:
            self.client.close()
            if self.cluster is not None:
                self.cluster.close()

    def count(self):
        """The number of workers now."""
        return len(self.client.scheduler_info(n_workers=-1)["workers"])

    def warm(self, target, values):
        """Warm every worker: first one per host (it fills a node-local cache), then the
        others (they load it)."""
        hosts = {}
        for address, info in self.client.scheduler_info(n_workers=-1)["workers"].items():
            hosts.setdefault(info.get("host"), []).append(address)
        first = [addresses[0] for addresses in hosts.values()]
        others = [address for addresses in hosts.values() for address in addresses[1:]]
        for group in (first, others):
            if group:
                try:
                    self.client.run(warm, target, values, workers=group)
                except Exception as error:  # noqa: BLE001 (a worker that cannot run softloco)
                    raise StudyError(f"the workers {group} cannot run the warm-up case "
                                     f"({type(error).__name__}: {error})") from None


def _killed(error):
    """The outcome of a case whose worker died too often (or that dask could not run)."""
    return {"status": "failed", "metrics": None, "error": f"{type(error).__name__}: {error}",
            "traceback": "".join(traceback.format_exception(error)), "warnings": [],
            "elapsed_s": None, "worker": None}


def run_cases(cluster, study, store, todo, progress, total):
    """Submit the cases ``todo`` and record each as it finishes; ``progress`` (a tqdm bar or
    None) shows done / running / failed. Ctrl-C cancels the rest (StudyInterrupted)."""
    from distributed import as_completed

    client = cluster.client
    target = client.scatter(study.target, broadcast=True, hash=False)
    futures = {}
    for case in todo:
        future = client.submit(execute, target, target_values(study, case.values),
                               str(store.result_path(case)), pure=False,
                               key=f"{study.name}-{case.id}-{time.time_ns()}")
        futures[future] = case
    pending = set(futures)
    try:
        for future in as_completed(futures):
            try:
                outcome = future.result()
            except Exception as error:  # noqa: BLE001 (KilledWorker and the like)
                outcome = _killed(error)
            record = store.save(futures[future], outcome)
            pending.discard(future)
            if progress is not None:
                _update(progress, store, cluster, len(pending), record)
    except KeyboardInterrupt:
        client.cancel(list(pending))
        done = sum(r["status"] == "done" for r in store.records.values())
        raise StudyInterrupted(done, total) from None


def _update(progress, store, cluster, pending, record):
    failed = sum(r["status"] == "failed" for r in store.records.values())
    progress.set_postfix(done=len(store.records) - failed, running=min(pending, cluster.count()),
                         failed=failed, refresh=False)
    progress.update(1)
    if record["status"] == "failed":
        progress.write(f"{record['id']} failed: {record['error'].splitlines()[0]}",
                       file=sys.stderr)
