"""Where a run executes: a Dask ``LocalCluster``, an existing scheduler, or a batch
cluster built with dask-jobqueue (SLURM, PBS).
"""

from __future__ import annotations

import contextlib
import json
import os
import secrets
import shlex
import shutil
import urllib.request
from collections.abc import Iterable, Iterator, Mapping
from typing import TYPE_CHECKING

from .._optional import require
from ..errors import InputError
from ._manifest import PURPOSE

if TYPE_CHECKING:  # the dist extra is optional: its types only for the checker
    from dask_jobqueue import JobQueueCluster
    from distributed import Client

__all__ = ["CLUSTERS", "THREAD_ENV", "WORKER_CONFIG", "make_cluster", "open_client",
           "dashboard_link", "check_workers", "visibility", "worker_sees", "unseen_error"]

#: Batch systems ``--cluster`` builds through dask-jobqueue.
CLUSTERS = {"slurm": "SLURMCluster", "pbs": "PBSCluster"}
#: Environment of every worker: one thread each for BLAS/OpenMP (OpenCV is pinned in
#: the task), so N single-threaded workers do not oversubscribe N cores.
THREAD_ENV = {"OMP_NUM_THREADS": "1", "OPENBLAS_NUM_THREADS": "1", "MKL_NUM_THREADS": "1",
              "NUMEXPR_NUM_THREADS": "1", "VECLIB_MAXIMUM_THREADS": "1"}
#: Dask settings of the workers texsketch starts (a local or a batch cluster): Dask's
#: statistical profiler off. It keeps a call tree per second of work for the last 1,000 s
#: (``distributed.admin.low-level-log-length``), twice, and made a worker's memory grow
#: by ~4 MiB a minute for the first 17 minutes of a run (none of it ours).
WORKER_CONFIG = {"distributed.worker.profile.enabled": False}


#: Dask's default ``pre-spawn-environ`` entry that the local workers run without: glibc
#: then gives freed memory back to the system above 64 KiB, and (any such variable fixes
#: glibc's thresholds) serves every array above 128 KiB from a fresh ``mmap``, paying its
#: page faults again on every allocation. Without it one local worker's CPU per output
#: at 512² with every side output was 0.340 -> 0.181 s, its memory 231 -> 279 MiB (the
#: freed memory glibc keeps for reuse, bounded by its own thresholds).
DASK_TRIM = ("MALLOC_TRIM_THRESHOLD_", "65536")


def _config_env(config: Mapping[str, object]) -> dict[str, str]:
    """Dask settings as the ``DASK_...`` environment variables a worker reads."""
    return {"DASK_" + k.upper().replace(".", "__").replace("-", "_"): str(v)
            for k, v in config.items()}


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
    are not oversubscribed by BLAS or OpenMP threads either, and :data:`WORKER_CONFIG`
    (``DASK_DISTRIBUTED__WORKER__PROFILE__ENABLED=False``).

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
        "job_script_prologue": [f"export {k}={v}" for k, v in
                                {**THREAD_ENV, **_config_env(WORKER_CONFIG)}.items()]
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
#: Probes one worker process remembers (one per run; a long-lived worker serves many).
REMEMBERED_PROBES = 16
#: probe path -> what this worker cannot see, or None. No lock: Dask pickles a function
#: by value when its module was imported twice (pytest's doctests), and a lock cannot be.
_SEEN: dict[str, str | None] = {}


def check_workers(client: Client, out: str | os.PathLike[str], inputs: Iterable[str]) -> None:
    """Check, once on every worker, that it sees the output folder and the input folders.

    The check of :func:`visibility` without a run: the workers there now, the probe
    removed after.

    Parameters
    ----------
    client : distributed.Client
        Connected to the workers to check.
    out : str or path-like
        The existing output folder they must see and write.
    inputs : iterable of str
        Absolute input files or folders they must see (as for :func:`visibility`).

    Raises
    ------
    InputError
        The first worker that cannot, in one line.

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
    with visibility(client, out, inputs):
        pass


@contextlib.contextmanager
def visibility(client: Client, out: str | os.PathLike[str],
               inputs: Iterable[str]) -> Iterator[str]:
    """Check every worker now, and yield the probe that checks the ones that join later.

    The output folder is recognised by a probe file with a random token written here
    (a worker on another machine with a folder of the same name does not pass), and must
    be writable; each input folder (absolute paths, listed in the probe) must exist on
    the worker and hold the first input file given in it (an empty folder of the same
    name, e.g. a mount point without its file system, does not pass). The workers
    connected now are checked at once (:meth:`Client.run`);
    the probe's path, given to every task, lets a worker that joins during the run
    check itself before its first task (:func:`worker_sees`, once per process). The
    probe is removed when the block ends.

    Parameters
    ----------
    client : distributed.Client
        The run's client.
    out : str or path-like
        The dataset folder (it exists).
    inputs : iterable of str
        Input files (their folders are checked, each with its first file) or folders,
        absolute, as seen here (at most :data:`CHECKED_FOLDERS` folders checked).

    Yields
    ------
    str
        The probe's absolute path.

    Raises
    ------
    InputError
        One line naming the first worker connected now that cannot see or write a folder
        (:func:`unseen_error`).
    """
    out = os.path.abspath(out)
    token = secrets.token_hex(16)
    probe = os.path.join(out, f".texsketch-probe-{token}")
    with open(probe, "w", encoding="utf-8") as f:
        json.dump({"token": token, "folders": _witnesses(inputs)}, f)
    try:
        seen = client.run(worker_sees, probe)
        for worker, problem in sorted(seen.items()):
            if problem:
                raise unseen_error(worker, problem)
        yield probe
    finally:
        with contextlib.suppress(OSError):
            os.unlink(probe)


def _witnesses(inputs: Iterable[str]) -> list[tuple[str, str | None]]:
    """(folder, the name of its first input file; None for a folder given as such), the
    first CHECKED_FOLDERS.
    """
    seen: dict[str, str | None] = {}
    for p in sorted(set(inputs)):
        folder, name = os.path.split(p) if os.path.isfile(p) else (p, None)
        if folder not in seen or seen[folder] is None:
            seen[folder] = name
    return sorted(seen.items())[:CHECKED_FOLDERS]


def unseen_error(worker: str, problem: str) -> InputError:
    """The one line that stops a run on a worker that cannot see its folders."""
    return InputError(f"worker {worker}: {problem}; workers must see the inputs and the "
                      "output folder at the same absolute paths (a shared file system)")


def worker_sees(probe: str) -> str | None:
    """On a worker: what it cannot see of the folders ``probe`` lists, or None.

    Checked once per process and probe (the result is remembered): the probe must hold
    the token its name carries, its folder must be writable, and every input folder it
    lists must exist and hold the file listed with it.

    Parameters
    ----------
    probe : str
        The path :func:`visibility` yields.

    Returns
    -------
    str or None
        ``"cannot see the output folder ..."``, ``"cannot write to ..."``, ``"cannot see
        the input folder ..."`` (``"...: NAME is not there"`` when the folder is there
        without the file), or None when every folder is there.
    """
    try:
        return _SEEN[probe]
    except KeyError:
        pass
    problem = _sees(probe)  # two threads may both check (VLM runs): no matter, no lock
    if len(_SEEN) >= REMEMBERED_PROBES:
        _SEEN.clear()  # the earlier runs'
    _SEEN[probe] = problem
    return problem


def _sees(probe: str) -> str | None:
    out, token = os.path.dirname(probe), os.path.basename(probe).rpartition("-")[2]
    try:
        with open(probe, encoding="utf-8") as f:
            listed = json.load(f)
        ok = isinstance(listed, dict) and listed.get("token") == token
    except (OSError, ValueError):
        ok = False
    if not ok:
        return f"cannot see the output folder {out}"
    if not os.access(out, os.W_OK):
        return f"cannot write to the output folder {out}"
    for d, name in listed.get("folders", []):
        if not os.path.isdir(d):
            return f"cannot see the input folder {d}"
        if name is not None and not os.path.exists(os.path.join(d, name)):
            return f"cannot see the input folder {d}: {name} is not there"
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
    environ = {k: v for k, v in dask.config.get("distributed.nanny.pre-spawn-environ",
                                                 {}).items()
               if (k, str(v)) != DASK_TRIM}  # Dask's default only: a user's own value stays
    with dask.config.set({"distributed.nanny.pre-spawn-environ": {**environ, **THREAD_ENV},
                          **WORKER_CONFIG}):  # the nannies pass their configuration on
        lc = distributed.LocalCluster(
            n_workers=n, threads_per_worker=threads, processes=True,
            dashboard_address=":0", silence_logs=40)  # any free port
    with lc, distributed.Client(lc) as c:
        yield c
