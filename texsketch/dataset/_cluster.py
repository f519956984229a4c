"""Where a run executes: a Dask ``LocalCluster``, an existing scheduler, or a batch
cluster built with dask-jobqueue (SLURM, PBS).
"""

from __future__ import annotations

import contextlib
import os
import secrets
import shlex
import shutil
import urllib.request
from collections.abc import Iterable, Iterator
from typing import TYPE_CHECKING

from .._optional import require
from ..errors import InputError
from ._manifest import PURPOSE

if TYPE_CHECKING:  # the dist extra is optional: its types only for the checker
    from dask_jobqueue import JobQueueCluster
    from distributed import Client

__all__ = ["CLUSTERS", "THREAD_ENV", "make_cluster", "open_client", "dashboard_link",
           "check_workers"]

#: Batch systems ``--cluster`` builds through dask-jobqueue.
CLUSTERS = {"slurm": "SLURMCluster", "pbs": "PBSCluster"}
#: Environment of every worker: one thread each for BLAS/OpenMP (OpenCV is pinned in
#: the task), so N single-threaded workers do not oversubscribe N cores.
THREAD_ENV = {"OMP_NUM_THREADS": "1", "OPENBLAS_NUM_THREADS": "1", "MKL_NUM_THREADS": "1",
              "NUMEXPR_NUM_THREADS": "1", "VECLIB_MAXIMUM_THREADS": "1"}


def make_cluster(kind: str, *, cores: int = 1, memory: str = "4GB", processes: int | None = None,
                 queue: str | None = None, account: str | None = None,
                 walltime: str | None = None, job_directives: Iterable[str] = (),
                 prologue: Iterable[str] = (), interface: str | None = None,
                 local_directory: str | None = None,
                 python: str | None = None) -> JobQueueCluster:
    """A dask-jobqueue cluster object (no job is submitted until it is scaled).

    One batch job asks for ``cores`` cores and runs ``processes`` single-threaded workers
    (``--nthreads 1``; fewer processes than cores leave cores free, e.g. for memory);
    the job script (``cluster.job_script()``) exports :data:`THREAD_ENV`, so the cores
    are not oversubscribed by BLAS or OpenMP threads either.

    Parameters
    ----------
    kind : {"slurm", "pbs"}
        The batch system (:data:`CLUSTERS`).
    cores : int
        Cores per job.
    memory : str
        Memory per job, e.g. ``"16GB"``.
    processes : int, optional
        Workers per job; default ``cores`` (one single-threaded worker per core).
    queue : str, optional
        The partition (SLURM) or queue (PBS).
    account : str, optional
        The account or project charged.
    walltime : str, optional
        The time limit of a job, ``HH:MM:SS``.
    job_directives : iterable of str
        Extra ``#SBATCH``/``#PBS`` lines, e.g. ``["--gres=tmp:10G"]``.
    prologue : iterable of str
        Shell lines run before the worker starts (``module load``, venv activation).
    interface : str, optional
        Network interface of the workers, e.g. ``"ib0"``.
    local_directory : str, optional
        Workers' scratch folder.
    python : str, optional
        The Python the workers run (default: this one).

    Returns
    -------
    dask_jobqueue.JobQueueCluster
        A ``SLURMCluster`` or ``PBSCluster``; :func:`open_client` scales it and closes
        it after.

    Raises
    ------
    InputError
        An unknown ``kind``, a count that is not a positive integer, more processes
        than cores, or an option the batch system refuses; a missing ``dist`` extra
        (:class:`~texsketch.extras.MissingDependency`).

    Examples
    --------
    >>> cluster = make_cluster("slurm", cores=4, memory="8GB", queue="short",
    ...                        walltime="00:30:00")
    >>> script = cluster.job_script()
    >>> cluster.close()
    >>> [line for line in script.splitlines() if line.startswith(("#SBATCH -p", "#SBATCH -t"))]
    ['#SBATCH -p short', '#SBATCH -t 00:30:00']
    >>> "export OMP_NUM_THREADS=1" in script, "--nthreads 1 " in script  # 4 workers, 1 thread each
    (True, True)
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
    kw: dict[str, object] = {
        # dask-jobqueue gives each worker cores / processes threads: it is told one core
        # per process, and the batch system is asked for all the cores below
        "cores": processes, "memory": memory, "processes": processes,
        "job_script_prologue": [f"export {k}={v}" for k, v in THREAD_ENV.items()]
        + _one_line_each(prologue, "--cluster-prologue"),
        "job_extra_directives": _one_line_each(job_directives, "--cluster-directive"),
        # the scheduler runs here, on the submit host: its dashboard on any free port (the
        # run prints the address), never on a fixed one that another cluster may hold
        "scheduler_options": {"dashboard_address": ":0"}}
    for name, text in (("queue", queue), ("account", account), ("walltime", walltime),
                       ("interface", interface), ("local_directory", local_directory),
                       ("python", python)):
        if text is not None:
            kw[name] = text
    try:
        kw.update(_job_cores(kind, cores, memory))
        return cls(**kw)
    except (ValueError, TypeError) as e:
        raise InputError(f"--cluster {kind}: {e}") from None


def _job_cores(kind: str, cores: int, memory: str) -> dict[str, object]:
    """The options that ask the batch system for ``cores`` cores per job."""
    if kind == "slurm":
        return {"job_cpu": cores}
    dask = require("dask", purpose=PURPOSE)
    pbs = require("dask_jobqueue.pbs", purpose=PURPOSE)
    mem = pbs.pbs_format_bytes_ceil(dask.utils.parse_bytes(memory))
    return {"resource_spec": f"select=1:ncpus={cores}:mem={mem}"}


def _wait_for_worker(client: Client, timeout: float, name: str) -> None:
    """Return when ``client`` has a worker; one line after ``timeout`` seconds."""
    if not timeout:
        return
    try:
        client.wait_for_workers(1, timeout=timeout)
    except TimeoutError:
        raise InputError(f"{name}: no worker joined within {timeout:g} s (jobs still "
                         "queued, or failing at start: see the batch system's logs; "
                         "raise --cluster-timeout)") from None


#: At most this many input folders are checked on each worker (and named in the error).
CHECKED_FOLDERS = 1000


def check_workers(client: Client, out: str | os.PathLike[str], folders: Iterable[str]) -> None:
    """Check, once on every worker, that it sees the output folder and the input folders.

    The output folder is recognised by a probe file with a random token written here
    (a worker on another machine with a folder of the same name does not pass), and must
    be writable; each input folder (absolute paths) must exist on the worker.

    Parameters
    ----------
    client : distributed.Client
        The run's client.
    out : str or path-like
        The dataset folder (it exists).
    folders : iterable of str
        The folders of the inputs, absolute (at most :data:`CHECKED_FOLDERS` checked).

    Raises
    ------
    InputError
        One line naming the worker and the first folder it cannot see or write.

    Examples
    --------
    >>> import distributed, tempfile
    >>> with tempfile.TemporaryDirectory() as tmp, distributed.Client(
    ...         processes=False, n_workers=1, dashboard_address=":0") as c:
    ...     check_workers(c, tmp, [tmp])
    ...     check_workers(c, tmp, [tmp + "/elsewhere"])  # doctest: +ELLIPSIS
    Traceback (most recent call last):
    ...
    texsketch.errors.InputError: worker ...: cannot see the input folder .../elsewhere; ...
    """
    out = os.path.abspath(out)
    token = secrets.token_hex(16)
    probe = os.path.join(out, f".texsketch-probe-{token}")
    with open(probe, "w", encoding="ascii") as f:
        f.write(token)
    try:
        seen = client.run(_sees, probe, token, sorted(set(folders))[:CHECKED_FOLDERS])
    finally:
        os.unlink(probe)
    for worker, problem in sorted(seen.items()):
        if problem:
            raise InputError(f"worker {worker}: {problem}; workers must see the inputs and "
                             "the output folder at the same absolute paths (a shared file "
                             "system)")


def _sees(probe: str, token: str, folders: list[str]) -> str | None:
    """On a worker: what it cannot see of :func:`check_workers`' folders, or None."""
    out = os.path.dirname(probe)
    try:
        with open(probe, encoding="ascii") as f:
            ok = f.read() == token
    except OSError:
        ok = False
    if not ok:
        return f"cannot see the output folder {out}"
    if not os.access(out, os.W_OK):
        return f"cannot write to the output folder {out}"
    for d in folders:
        if not os.path.isdir(d):
            return f"cannot see the input folder {d}"
    return None


def dashboard_link(client: Client, timeout: float = 2.0) -> str | None:
    """The address of the scheduler's Dask dashboard, or None when it serves none.

    Every scheduler runs an HTTP server (Dask reports it as ``"dashboard"`` even when
    it was started with ``--no-dashboard`` or without bokeh); this asks its ``/status``
    page and returns the link only when that is a dashboard.

    Parameters
    ----------
    client : distributed.Client
        Connected to the scheduler.
    timeout : float
        Seconds to wait for the page.

    Returns
    -------
    str or None
        ``http://host:port/status``, or None.
    """
    try:
        link = client.dashboard_link
    except (AttributeError, KeyError):
        return None
    if not link:
        return None
    try:
        direct = urllib.request.build_opener(urllib.request.ProxyHandler({}))  # no proxy
        with direct.open(link, timeout=timeout) as r:
            page = r.read(1 << 16).decode("utf-8", "replace")
    except (OSError, ValueError):
        return None
    return None if "Dask needs bokeh" in page else link


def _one_line_each(lines: Iterable[str], flag: str) -> list[str]:
    """Job-script lines as given, refusing any that would inject another line."""
    out = list(lines)
    for text in out:
        if "\n" in text or "\r" in text:
            raise InputError(f"{flag}: {text[:60]!r} holds a line break; give one line per flag")
    return out


@contextlib.contextmanager
def open_client(*, client: Client | None = None, workers: int | None = None,
                scheduler: str | None = None, cluster: JobQueueCluster | None = None,
                jobs: int = 1, dashboard: bool = False, threads: int = 1,
                timeout: float = 0) -> Iterator[Client]:
    """Yield the ``distributed.Client`` a run works on; what is created here is closed after.

    The first of these that is given decides: ``client``, ``scheduler``, ``cluster``;
    otherwise a new ``LocalCluster`` of ``workers`` processes.

    Parameters
    ----------
    client : distributed.Client, optional
        Used as it is (and left open).
    workers : int, optional
        Processes of a new local cluster (default: one per core).
    scheduler : str, optional
        Address of a running scheduler, e.g. ``"tcp://host:8786"``.
    cluster : dask_jobqueue.JobQueueCluster, optional
        A batch cluster from :func:`make_cluster`, scaled to ``jobs`` jobs.
    jobs : int
        Batch jobs to submit with ``cluster``.
    dashboard : bool
        Accepted for symmetry with :func:`texsketch.dataset.generate`, which prints the
        dashboard address; a local cluster always serves it on a free port.
    threads : int
        Threads per local worker: 1, unless the work waits on a server (VLM planning).
    timeout : float
        With ``scheduler`` or ``cluster``: seconds to wait for the first worker to
        join (0 = no wait: a scheduler without workers then waits for them forever).

    Yields
    ------
    distributed.Client
        The client to submit the tasks to, with at least one worker when ``timeout``
        is given.

    Raises
    ------
    InputError
        A scheduler that cannot be reached, a batch system whose submit command
        (``sbatch``, ``qsub``) is not on the ``PATH``, no worker within ``timeout``, a
        worker count that is not a positive integer, or a missing ``dist`` extra.

    Examples
    --------
    An existing client passes through (a run on a cluster the caller manages):

    >>> import distributed
    >>> with distributed.Client(processes=False, n_workers=1, dashboard_address=":0") as own:
    ...     with open_client(client=own) as c:
    ...         c is own, c.submit(sum, [1, 2]).result()
    (True, 3)
    """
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
            _wait_for_worker(c, timeout, f"--scheduler {scheduler}")
            yield c
        return
    if cluster is not None:
        name = f"--cluster {type(cluster).__name__.removesuffix('Cluster').lower()}"
        submit = getattr(cluster.job_cls, "submit_command", None) or ""
        if submit and shutil.which(shlex.split(submit)[0]) is None:
            cluster.close()
            raise InputError(f"{name}: {submit!r} is not on the PATH; run on a submit "
                             "host of the batch system (or use --scheduler)")
        with cluster:
            cluster.scale(jobs=jobs)
            with distributed.Client(cluster) as c:
                _wait_for_worker(c, timeout, name)
                yield c
        return
    n = (os.cpu_count() or 1) if workers is None else workers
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
