"""Where a run executes: a Dask ``LocalCluster``, an existing scheduler, or a batch
cluster built with dask-jobqueue (SLURM, PBS)."""

from __future__ import annotations

import contextlib
import os

from .._optional import require
from ..errors import InputError
from ._manifest import PURPOSE

__all__ = ["CLUSTERS", "THREAD_ENV", "make_cluster", "open_client"]

#: Batch systems ``--cluster`` builds through dask-jobqueue.
CLUSTERS = {"slurm": "SLURMCluster", "pbs": "PBSCluster"}
#: Environment of every worker: one thread each for BLAS/OpenMP (OpenCV is pinned in
#: the task), so N single-threaded workers do not oversubscribe N cores.
THREAD_ENV = {"OMP_NUM_THREADS": "1", "OPENBLAS_NUM_THREADS": "1", "MKL_NUM_THREADS": "1",
              "NUMEXPR_NUM_THREADS": "1", "VECLIB_MAXIMUM_THREADS": "1"}


def make_cluster(kind: str, *, cores: int = 1, memory: str = "4GB", processes: int | None = None,
                 queue: str | None = None, account: str | None = None,
                 walltime: str | None = None, job_directives=(), prologue=(),
                 interface: str | None = None, local_directory: str | None = None,
                 python: str | None = None):
    """A dask-jobqueue cluster object (no job is submitted until it is scaled).

    Parameters
    ----------
    kind : {"slurm", "pbs"}
    cores, memory : per job (one batch job = ``processes`` workers of one thread each).
    processes : int, optional
        Workers per job; default ``cores`` (one single-threaded worker per core).
    queue, account, walltime : the batch system's partition/queue, account, time limit.
    job_directives : extra ``#SBATCH``/``#PBS`` lines, e.g. ``["--gres=tmp:10G"]``.
    prologue : shell lines run before the worker starts (``module load``, venv activation).
    interface : network interface of the workers (``ib0``), optional.

    The job script (``cluster.job_script()``) exports :data:`THREAD_ENV`.
    """
    if kind not in CLUSTERS:
        raise InputError(f"--cluster: unknown {kind!r}; valid: {', '.join(CLUSTERS)}")
    for name, v in (("cores", cores), ("processes", processes)):
        if v is not None and (isinstance(v, bool) or not isinstance(v, int) or v < 1):
            raise InputError(f"--cluster-{name}: expected a positive integer, got {v!r}")
    processes = processes or cores
    if processes > cores:
        raise InputError(f"--cluster-processes {processes} exceeds --cluster-cores {cores}")
    jq = require("dask_jobqueue", purpose=PURPOSE)
    cls = getattr(jq, CLUSTERS[kind])
    kw = {"cores": cores, "memory": memory, "processes": processes,
          "job_script_prologue": [f"export {k}={v}" for k, v in THREAD_ENV.items()]
          + list(prologue),
          "job_extra_directives": list(job_directives)}
    for name, v in (("queue", queue), ("account", account), ("walltime", walltime),
                    ("interface", interface), ("local_directory", local_directory),
                    ("python", python)):
        if v is not None:
            kw[name] = v
    try:
        return cls(**kw)
    except (ValueError, TypeError) as e:
        raise InputError(f"--cluster {kind}: {e}") from None


@contextlib.contextmanager
def open_client(*, client=None, workers: int | None = None, scheduler: str | None = None,
                cluster=None, jobs: int = 1, dashboard: bool = False, threads: int = 1):
    """Yield a ``distributed.Client``: the one given, one on ``scheduler``, on a
    jobqueue ``cluster`` scaled to ``jobs`` jobs, or on a new ``LocalCluster`` of
    ``workers`` processes with ``threads`` threads each (1 unless the work waits on a
    server, as VLM planning does). Whatever is created here is closed after."""
    distributed = require("distributed", purpose=PURPOSE)
    if client is not None:
        yield client
        return
    if scheduler is not None:
        try:
            c = distributed.Client(scheduler, timeout="30s")
        except (OSError, TimeoutError, ValueError) as e:
            raise InputError(f"--scheduler {scheduler}: cannot connect ({e})") from None
        with c:
            yield c
        return
    if cluster is not None:
        cluster.scale(jobs=jobs)
        with cluster, distributed.Client(cluster) as c:
            yield c
        return
    n = workers or os.cpu_count() or 1
    if isinstance(n, bool) or not isinstance(n, int) or n < 1:
        raise InputError(f"--workers: expected a positive integer, got {workers!r}")
    dask = require("dask", purpose=PURPOSE)
    with dask.config.set({"distributed.nanny.pre-spawn-environ": {
            **dask.config.get("distributed.nanny.pre-spawn-environ", {}), **THREAD_ENV}}):
        lc = distributed.LocalCluster(
            n_workers=n, threads_per_worker=threads, processes=True,
            dashboard_address=":0", silence_logs=40)  # any free port
    with lc, distributed.Client(lc) as c:
        yield c
