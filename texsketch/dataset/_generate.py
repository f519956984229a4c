"""``generate()``: inputs × styles × variants → a paired dataset, on Dask."""

from __future__ import annotations

import contextlib
import hashlib
import inspect
import itertools
import json
import os
import sys
import time
from collections import Counter
from collections.abc import Callable, Generator, Iterable, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any, TextIO

from .. import (
    __version__,
    _options,  # the module: texsketch.settings lists this package's settings
)
from .._optional import require
from ..color import DEFAULT_METHOD, METHOD_OPTIONS
from ..errors import InputError
from ..io import write_text
from ..pipeline import plan_options
from ..seeds import check_seed
from ..styles import load_style, preset_names
from ._card import CardStats, write_card
from ._cluster import dashboard_link, open_client, unseen_error, visibility
from ._hf import DEFAULT_SPLIT, HFWriter
from ._inputs import Input, check_size, discover
from ._jitter import jitter_style
from ._manifest import FILE_KINDS, PURPOSE, merge_parts
from ._resume import PriorRows, trusted_inputs
from ._samples import split_of
from ._settings import DatasetSettings
from ._task import part_path, run_task
from ._webdataset import ShuffleBuffer, SplitShards

if TYPE_CHECKING:  # the dist extra is optional: its types only for the checker
    from dask_jobqueue import JobQueueCluster
    from distributed import Client

    from ..styles import Style

__all__ = ["generate", "Summary", "FORMATS", "MANAGED"]

#: Output formats: the file tree (always written: it is the resumable state) and,
#: with ``webdataset``, tar shards of it as well; with ``hf``, Hugging Face Parquet
#: shards and a dataset card (``hf/``).
FORMATS = ("files", "webdataset", "hf")
#: Folders (and top-level files) of a dataset that a run owns.
MANAGED = ("sketches", "labels", "color", "flat", "fields", "inputs", "parts", "shards",
           "hf")
#: The folders of per-output files, whose files the manifest lists.
STALE_FOLDERS = ("sketches", "labels", "color", "flat", "fields", "inputs")


@dataclass
class Summary:
    """What a :func:`generate` run did.

    Parameters
    ----------
    total : int
        Inputs of the run.
    done : int
        Inputs colorized by this run.
    skipped : int
        Inputs already finished by an earlier run (their files checked by hash).
    failed : int
        Inputs that failed (recorded in ``failures.jsonl``, the run goes on).
    outputs : int
        Colored outputs in the dataset (done and skipped inputs).
    seconds : float
        Wall time of the run.
    out : Path
        The dataset folder.
    failures : list of dict
        One record per failed input: ``id``, ``key``, ``source`` and ``error``.
    strict : bool
        Whether any failure makes the exit code 2 (see :attr:`exit_code`).
    made : int
        Outputs colorized by this run (not the skipped ones): the rate counts these.

    Examples
    --------
    >>> s = Summary(total=3, done=2, skipped=0, failed=1, outputs=4, seconds=2.0,
    ...             out=Path("data"), made=4)
    >>> s.line()
    '2 done, 0 skipped, 1 failed of 3 inputs; 4 outputs in data (2.0 s, 2.00 outputs/s)'
    >>> Summary(**{**vars(s), "skipped": 2, "done": 0, "made": 0}).line()[-23:]
    '(2.0 s, 0.00 outputs/s)'
    >>> s.exit_code, Summary(**{**vars(s), "strict": True}).exit_code
    (0, 2)
    """

    total: int
    done: int
    skipped: int
    failed: int
    outputs: int
    seconds: float
    out: Path
    failures: list[dict[str, Any]] = field(default_factory=list)
    strict: bool = False
    made: int = 0

    @property
    def exit_code(self) -> int:
        """2 when every input failed (or any, with ``strict``), else 0."""
        if self.failed and (self.strict or self.failed == self.total):
            return 2
        return 0

    def line(self) -> str:
        """The run in one line, as ``texsketch generate`` prints it.

        Returns
        -------
        str
            Counts, the folder, the time and the rate.
        """
        rate = self.made / self.seconds if self.seconds > 0 else 0.0
        return (f"{self.done} done, {self.skipped} skipped, {self.failed} failed of "
                f"{self.total} inputs; {self.outputs} outputs in {self.out} "
                f"({self.seconds:.1f} s, {rate:.2f} outputs/s)")


class _Progress:
    """done/total, rate and ETA on one terminal line (silent when not a terminal).

    The rate and the ETA count only work done (not skipped inputs) and start when the
    workers are up (:meth:`start`), not while a cluster starts.
    """

    def __init__(self, total: int, per_input: int, stream: TextIO | None = None,
                 enabled: bool = True) -> None:
        self.total, self.per_input = total, per_input
        self.stream = stream or sys.stderr
        self.on = enabled and self.stream.isatty()
        self.n = self.n_done = self.made = 0
        self.t0 = time.perf_counter()

    def start(self) -> None:
        """Start the clock (the workers are up)."""
        self.t0 = time.perf_counter()

    def update(self, made: int, done: bool = True) -> None:
        self.n += 1
        self.n_done += done
        self.made += made if done else 0
        if not self.on:
            return
        dt = max(time.perf_counter() - self.t0, 1e-9)
        if self.n_done:
            m, s = divmod(int((self.total - self.n) * dt / self.n_done), 60)
            eta = f"{m // 60}:{m % 60:02d}:{s:02d}"
        else:
            eta = "-:--:--"
        bar = int(30 * self.n / max(self.total, 1))
        self.stream.write(f"\rgenerate [{'#' * bar}{'.' * (30 - bar)}] {self.n}/{self.total} "
                          f"inputs, {self.made / dt:.2f} outputs/s, ETA {eta} ")
        self.stream.flush()

    def close(self) -> None:
        if self.on:
            self.stream.write("\n")
            self.stream.flush()


def _style_list(styles: str | Iterable[str | os.PathLike[str] | Style]) -> list[tuple[str, Style]]:
    """(label, Style) per requested style; the label names the output folder and keys seeds."""
    if isinstance(styles, str):
        styles = [s for s in styles.split(",") if s.strip()]
    out: list[tuple[str, Style]] = []
    labels: set[str] = set()
    for s in styles:
        s = str(s).strip()
        label = s if s in preset_names() else Path(s).stem
        if label in labels:
            raise InputError(f"styles: {label!r} is given twice")
        labels.add(label)
        out.append((label, load_style(s)))
    if not out:
        raise InputError("styles: give at least one style")
    return out


def _sweep(out: Path) -> int:
    """Remove the temporary files of interrupted atomic writes (``.NAME.XXXX.ext``)."""
    n = 0
    roots = [out / d for d in MANAGED if (out / d).is_dir()]
    candidates = [p for p in out.glob(".*") if p.is_file()]
    for r in roots:
        candidates += [p for p in r.rglob(".*") if p.is_file()]
    for p in candidates:
        p.unlink(missing_ok=True)
        n += 1
    return n


def _fingerprint(payload: dict) -> str:
    text = json.dumps(payload, sort_keys=True, default=str)
    return hashlib.sha256(text.encode()).hexdigest()[:16]


def _check_int(name: str, v: object, lo: int = 1) -> None:
    if isinstance(v, bool) or not isinstance(v, int) or v < lo:
        raise InputError(f"{name}: expected an integer >= {lo}, got {v!r}")


def generate(
    inputs: Iterable[str | os.PathLike[str] | Input],
    out: str | os.PathLike[str],
    *,
    styles: str | Iterable[str | os.PathLike[str] | Style] = ("base",),
    variants: int = 1,
    seed: int = 0,
    style_jitter: float = 0.0,
    size: int | None = None,
    line_width: float | None = None,
    layout: str = "auto",
    class_map: Mapping[str, str] | str | os.PathLike[str] | None = None,
    limit: int | None = None,
    shuffle: bool = False,
    subset_seed: int | None = None,
    colors: str | Mapping[str, Any] = DEFAULT_METHOD,
    segmenter: str = "lineart",
    save_fields: bool = False,
    format: str = "files",
    shard_size: int = 1000,
    strict: bool = False,
    client: Client | None = None,
    workers: int | None = None,
    scheduler: str | None = None,
    cluster: JobQueueCluster | None = None,
    jobs: int = 1,
    dashboard: bool = False,
    vlm_concurrency: int = 1,
    dataset: DatasetSettings | None = None,
    command: str | None = None,
    progress: bool = True,
    log: Callable[[str], object] | None = None,
    **overrides: Any,
) -> Summary:
    r"""Generate a paired sketch→color dataset: every input × style × variant.

    Each output is :func:`texsketch.colorize` of one input in one style with its own
    seed ``derive_seed(seed, input key, style, variant)``, so the bytes do not depend
    on the workers or the order. The folder holds the normalised sketches, the label
    maps, the colored and flat-colored images, ``manifest.parquet`` (one row per
    output with every parameter and the sha256 of every file), ``failures.jsonl`` and
    ``dataset_card.md``; see ``docs/generate.md``. Every setting is checked once,
    before any input is read.

    Parameters
    ----------
    inputs : iterable of str, path-like or Input
        Files, folders, globs, list files, QuickDraw ``.ndjson`` (see
        :func:`texsketch.dataset.discover`), or inputs already discovered.
    out : str or path-like
        The dataset folder. Re-running into it skips finished inputs.
    styles : str or iterable of str, path-like or Style
        Presets or TOML files (``"base,cel,watercolor"``).
    variants : int
        Outputs per input and style. Each has its own seed: light angle and palette
        differ.
    seed : int
        The run's seed.
    style_jitter : float
        0 = the presets as they are; otherwise shader parameters are sampled around
        each preset per output (amount × the spreads of
        :data:`texsketch.dataset.JITTER`).
    size : int, optional
        N: the long side of the normalised sketches (down- or upsampled), or their
        N × N size with ``fit="pad"|"crop"|"resize"``, and the canvas of rasterised
        QuickDraw drawings (:data:`~texsketch.dataset.QUICKDRAW_SIZE` when not
        given).
    line_width : float, optional
        QuickDraw line width, px.
    layout : str
        How folders are read, see :func:`texsketch.dataset.discover`.
    class_map : mapping or str or path-like, optional
        Folder name → class name, see :func:`texsketch.dataset.discover`.
    limit : int, optional
        At most this many inputs (after ``shuffle``).
    shuffle : bool
        Shuffle the inputs (seeded by ``subset_seed``) before ``limit``.
    subset_seed : int, optional
        The seed of ``shuffle``'s order (so of ``limit``'s subset); default ``seed``.
        Give it to change the style seed without changing the subset.
    colors : str or mapping
        As for :func:`texsketch.colorize`; categories from the layout are passed as
        the ``category`` hint to the planners that take it.
    segmenter : str
        The §3.1 back end, as for :func:`texsketch.colorize`.
    save_fields : bool
        Also write the §3.3 descriptor fields per output (``.npz``).
    format : {"files", "webdataset", "hf"}
        ``webdataset`` also writes ``shards/shard-NNNNNN.tar`` of ``shard_size``
        samples each (``shards/SPLIT/...`` with splits); ``hf`` writes
        ``hf/data/SPLIT-NNNNN-of-MMMMM.parquet`` in the layout of the Hugging Face
        ``datasets`` ``Image`` feature and the dataset card ``hf/README.md``.
    shard_size : int
        Samples per WebDataset or Parquet shard.
    strict : bool
        Exit code 2 on any failed input (otherwise only when all failed).
    client : distributed.Client, optional
        Run on this client (left open).
    workers : int, optional
        Processes of a new local cluster, one thread each (default: one per core).
    scheduler : str, optional
        Address of a running Dask scheduler.
    cluster : dask_jobqueue.JobQueueCluster, optional
        A batch cluster (:func:`texsketch.dataset.make_cluster`), scaled to ``jobs``.
    jobs : int
        Batch jobs to submit with ``cluster``.
    dashboard : bool
        Log the Dask dashboard address for a local cluster too.
    vlm_concurrency : int
        With ``colors="vlm"``: VLM plans in flight per worker process.
    dataset : DatasetSettings, optional
        Fitting, splits and augmentations of the samples
        (:class:`~texsketch.dataset.DatasetSettings`); its fields can also be given by
        name among ``overrides`` (``fit="pad"``, ``splits="train=0.9,val=0.1"``,
        ``aug_wobble=2.0``).
    command : str, optional
        The command line that started the run, for the Hugging Face card (which
        always records the equivalent :func:`generate` call).
    progress : bool
        Draw a progress line on stderr when it is a terminal.
    log : callable, optional
        Receives the run's messages (default: print to stderr).
    **overrides
        Any :func:`texsketch.colorize` stage parameter (``min_area=``, ``sigma=``, ...)
        or :class:`~texsketch.dataset.DatasetSettings` field.

    Returns
    -------
    Summary
        Counts, failures and the exit code the command line returns.

    Raises
    ------
    InputError
        A bad setting or no inputs, before any work; a missing ``dist`` extra. A bad
        input is not an error: it is recorded in ``failures.jsonl`` and skipped.

    Examples
    --------
    Two 32-pixel QuickDraw drawings, on a client in this process:

    >>> import json, tempfile, distributed
    >>> lines = [json.dumps({"word": "box", "key_id": str(i),
    ...                      "drawing": [[[0, 90, 90, 0, 0], [0, 0, 90, 90, 0]]]})
    ...          for i in (1, 2)]
    >>> with tempfile.TemporaryDirectory() as tmp, distributed.Client(
    ...         processes=False, n_workers=1, dashboard_address=":0") as client:
    ...     _ = (Path(tmp) / "box.ndjson").write_text("\n".join(lines))
    ...     summary = generate([Path(tmp) / "box.ndjson"], Path(tmp) / "data", size=32,
    ...                        client=client, progress=False, log=lambda msg: None)
    ...     made = sorted(p.name for p in (Path(tmp) / "data" / "color" / "base").rglob("*.png"))
    >>> summary.done, summary.outputs, summary.exit_code, made
    (2, 2, 0, ['1_v0.png', '2_v0.png'])
    """
    require("distributed", purpose=PURPOSE)
    require("pyarrow", purpose=PURPOSE)
    t_start = time.perf_counter()
    log = log or (lambda msg: print(msg, file=sys.stderr))
    run = _checked(out, styles=styles, variants=variants, seed=seed, style_jitter=style_jitter,
                   size=size, line_width=line_width, colors=colors, segmenter=segmenter,
                   save_fields=save_fields, format=format, shard_size=shard_size,
                   vlm_concurrency=vlm_concurrency, dataset=dataset, overrides=overrides)
    found, named = _find(inputs, run.out, layout=layout, class_map=class_map, limit=limit,
                         shuffle=shuffle, seed=run.seed if subset_seed is None
                         else check_seed(subset_seed))
    run.out.mkdir(parents=True, exist_ok=True)
    swept = _sweep(run.out)
    if swept:
        log(f"texsketch generate: removed {swept} temporary file(s) of an interrupted run")
    tally = _execute(run, found, log=log, progress=progress, client=client, workers=workers,
                     scheduler=scheduler, cluster=cluster, jobs=jobs, dashboard=dashboard)
    stats, listed, shards = _write_results(run, tally)
    _stale(run.out, listed, {part_path(run.out, i) for i in tally.finished},
           prune=run.ds.prune, log=log)
    summary = Summary(total=len(found), done=tally.done, skipped=tally.skipped,
                      failed=len(tally.failures), outputs=tally.outputs,
                      seconds=time.perf_counter() - t_start, out=run.out,
                      failures=tally.failures, strict=strict, made=tally.made)
    write_card(run.out, stats, summary, styles=run.labels, variants=run.variants,
               seed=run.seed, jitter=run.jitter, fmt=run.format, dataset=run.ds, size=run.size)
    if isinstance(shards, HFWriter):
        _hf_card(shards, run, named, command=command, given={
            "layout": layout, "limit": limit, "shuffle": shuffle, "colors": colors})
    return summary


@dataclass
class _Run:
    """The checked settings of one :func:`generate` run (see its parameters)."""

    out: Path
    seed: int
    variants: int
    jitter: float  # as given (the fingerprint holds it so)
    size: int | None
    line_width: float | None
    colors: dict[str, Any]
    method: str
    segmenter: str
    save_fields: bool
    format: str
    shard_size: int
    vlm_concurrency: int
    ds: DatasetSettings
    styles: list[tuple[str, Style]]
    overrides: dict[str, Any]

    @property
    def labels(self) -> list[str]:
        """The style labels of the outputs (``sampled<k>`` with a style sampler)."""
        if self.ds.sampler_families:
            return [f"sampled{k}" for k in range(self.ds.styles_per_input)]
        return [label for label, _ in self.styles]


def _checked(out: str | os.PathLike[str], *, styles: Any, variants: int, seed: int,
             style_jitter: float, size: int | None, line_width: float | None,
             colors: str | Mapping[str, Any], segmenter: str, save_fields: bool, format: str,
             shard_size: int, vlm_concurrency: int, dataset: DatasetSettings | None,
             overrides: dict[str, Any]) -> _Run:
    """Every setting checked once, before any input is read (one InputError)."""
    _check_int("variants", variants)
    _check_int("vlm_concurrency", vlm_concurrency)
    _check_int("shard_size", shard_size)
    if size is not None:
        check_size(size)  # before any input is resampled to it
    if format not in FORMATS:
        raise InputError(f"format: unknown {format!r}; valid: {', '.join(FORMATS)}")
    seed = check_seed(seed)
    own = {k: overrides.pop(k) for k in DatasetSettings.names() if k in overrides}
    ds = DatasetSettings.from_options(dataset, **own)
    if ds.fit != "long" and size is None:
        raise InputError(f"fit: {ds.fit!r} needs a size (--size N)")
    style_list = _style_list(styles)
    jitter_style(style_list[0][1], 0, style_jitter)  # validates the amount
    ckw = plan_options(colors)
    method = ckw.get("method", DEFAULT_METHOD)
    if method not in METHOD_OPTIONS:
        raise InputError(f"colors: unknown planner {method!r}; valid: {', '.join(METHOD_OPTIONS)}")
    # unknown names and bad values fail here, once, not in every task
    _options.check_run_options(segmenter=segmenter, colors=ckw, styles=[st for _, st in style_list],
                               seed=seed, overrides=overrides)
    if method == "vlm" and "cache_dir" not in ckw:  # a resumed run does not pay twice
        ckw["cache_dir"] = str(Path(out) / "cache" / "vlm")
    path = Path(out)
    if path.exists() and not path.is_dir():
        raise InputError(f"{path}: exists and is not a folder")
    return _Run(out=path, seed=seed, variants=variants, jitter=style_jitter, size=size,
                line_width=line_width, colors=ckw, method=method, segmenter=segmenter,
                save_fields=save_fields, format=format, shard_size=shard_size,
                vlm_concurrency=vlm_concurrency, ds=ds, styles=style_list,
                overrides=overrides)


def _find(inputs: Iterable[str | os.PathLike[str] | Input], out: Path, *, layout: str,
          class_map: Mapping[str, str] | str | os.PathLike[str] | None, limit: int | None,
          shuffle: bool, seed: int) -> tuple[list[Input], list[object]]:
    """The run's inputs, and how they were given (for the card's call)."""
    items = list(inputs)
    given = [i for i in items if isinstance(i, Input)]
    paths = [i for i in items if not isinstance(i, Input)]
    if given and paths:
        raise InputError("inputs: give paths or Input records, not both")
    if given:
        return (given[:limit] if limit else given), [i.key for i in given]
    # a dataset inside an input folder is not its own input on a re-run
    found = discover(paths, layout=layout, class_map=class_map, limit=limit, shuffle=shuffle,
                     exclude=out, seed=seed)
    return found, list(paths)


def _tasks(run: _Run, found: list[Input]) -> list[dict[str, Any]]:
    """One task per input; paths absolute (a worker's working folder may differ)."""
    ds = run.ds
    config = _fingerprint({
        "version": __version__, "seed": run.seed, "variants": run.variants,
        "jitter": run.jitter, "size": run.size, "line_width": run.line_width,
        "segmenter": run.segmenter,
        "colors": {k: v for k, v in run.colors.items() if k != "cache_dir"},  # where, not what
        "save_fields": run.save_fields, "overrides": run.overrides,
        "styles": [(label, st.params) for label, st in run.styles],
        # only what changes the files (not splits or the licence), and only when set,
        # so a run without these options keeps its fingerprint
        **({"dataset": {k: v for k, v in ds.changed.items() if k != "splits"}}
           if set(ds.changed) - {"splits"} else {}),
    })
    colors = dict(run.colors)
    if "cache_dir" in colors:
        colors["cache_dir"] = os.path.abspath(colors["cache_dir"])
    base = {
        "out": os.path.abspath(run.out), "config": config, "seed": run.seed,
        "variants": run.variants, "jitter": float(run.jitter), "size": run.size,
        "line_width": run.line_width, "colors": colors, "segmenter": run.segmenter,
        "save_fields": run.save_fields, "styles": run.styles, "options": run.overrides,
        "vlm": run.method == "vlm", "vlm_concurrency": run.vlm_concurrency,
        "category_hint": "category" in METHOD_OPTIONS[run.method], "dataset": ds,
        "verify": ds.verify,
    }
    return [dict(base, input={**vars(i), "resolved": os.path.abspath(i.source)})
            for i in found]


@dataclass
class _Tally:
    """What the workers reported."""

    done: int = 0
    skipped: int = 0
    outputs: int = 0
    made: int = 0  # outputs colorized by this run
    finished: list[str] = field(default_factory=list)  # ids of inputs whose part is complete
    failures: list[dict[str, Any]] = field(default_factory=list)
    per_split: Counter[str] = field(default_factory=Counter)  # outputs (the HF shard counts)
    trusted: dict[str, int] = field(default_factory=dict)  # skipped by the manifest: rows


def _execute(run: _Run, found: list[Input], *, log: Callable[[str], object], progress: bool,
             client: Client | None, workers: int | None, scheduler: str | None,
             cluster: JobQueueCluster | None, jobs: int, dashboard: bool) -> _Tally:
    """Run every task on Dask, the workers checked first; the results tallied."""
    tasks = _tasks(run, found)
    keys = {i.id: i.key for i in found}
    tally = _Tally()
    if tasks and not run.ds.verify:  # inputs the previous manifest vouches for: no task
        tally.trusted = trusted_inputs(
            run.out / "manifest.parquet", {i.id: (tasks[0]["config"], i.key, i.display)
                                           for i in found},
            {i.id: part_path(run.out, i.id) for i in found})
        tasks = [t for t in tasks if Input(**t["input"]).id not in tally.trusted]
    bar = _Progress(len(found), len(run.labels) * run.variants, enabled=progress)
    threads = run.vlm_concurrency if run.method == "vlm" else 1
    with open_client(client=client, workers=workers, scheduler=scheduler, cluster=cluster,
                     jobs=jobs, dashboard=dashboard, threads=threads,
                     timeout=run.ds.cluster_timeout) as c:
        link = (dashboard_link(c) if client is not None or scheduler or cluster or dashboard
                else None)
        if link:
            log(f"texsketch generate: Dask dashboard at {link}")
        # the inputs seen here (a list file's missing entry fails in its task); the
        # workers there now are checked at once, a worker that joins later by its first task
        with visibility(c, run.out, {p for p in {t["input"]["resolved"] for t in tasks}
                                     if os.path.exists(p)}) as probe:
            for t in tasks:
                t["probe"] = probe
            bar.start()
            with contextlib.closing(_run_all(c, tasks)) as results:  # closed on a stop
                _tally_all(tally, itertools.chain(
                    ({"status": "skipped", "id": i, "outputs": n}
                     for i, n in tally.trusted.items()), results), keys, run, bar)
    bar.close()
    tally.failures.sort(key=lambda f: f["id"])
    return tally


def _tally_all(tally: _Tally, results: Iterable[dict[str, Any]], keys: dict[str, str],
               run: _Run, bar: _Progress) -> None:
    """Count the results as they come; a worker that cannot see the folders stops the run."""
    for res in results:
        made = 0
        if res["status"] == "unseen":
            raise unseen_error(res["worker"], res["error"])
        if res["status"] == "failed":
            tally.failures.append(res)
        else:
            tally.finished.append(res["id"])
            split = split_of(keys[res["id"]], run.ds.split_table) or DEFAULT_SPLIT
            tally.per_split[split] += res["outputs"]
            made = res["outputs"]
            tally.outputs += made
            tally.done += res["status"] == "done"
            tally.skipped += res["status"] == "skipped"
            tally.made += made if res["status"] == "done" else 0
        bar.update(made, done=res["status"] == "done")


def _write_results(run: _Run, tally: _Tally
                   ) -> tuple[CardStats, set[str], SplitShards | HFWriter | None]:
    """``failures.jsonl``, the manifest and the shards; the card's counts, every file
    the manifest lists (relative paths) and the (closed) shard writer.
    """
    out, ds = run.out, run.ds
    write_text(out / "failures.jsonl",
               "".join(json.dumps({k: v for k, v in f.items() if k != "status"},
                                  sort_keys=True) + "\n" for f in tally.failures))
    stats = CardStats()
    listed: set[str] = set()
    parts = [part_path(out, i) for i in sorted(tally.finished)]
    with contextlib.ExitStack() as stack:
        shards: SplitShards | HFWriter | None = None
        if run.format == "webdataset":
            shards = stack.enter_context(SplitShards(out, run.shard_size))
        elif run.format == "hf":
            shards = stack.enter_context(HFWriter(out, run.shard_size, tally.per_split, ds))
        feed = ShuffleBuffer(shards, ds.shuffle_buffer, run.seed) if shards is not None else None

        def on_row(row: dict[str, Any]) -> None:
            stats.add(row)
            listed.update(row[f"{k}_path"] for k in FILE_KINDS if row[f"{k}_path"])
            if feed is not None:
                feed.add(row)

        table = ds.split_table
        previous = PriorRows(out / "manifest.parquet") if tally.trusted else None
        trusted = {part_path(out, i): i for i in tally.trusted}
        merge_parts(parts, out / "manifest.parquet", on_row,
                    split=(lambda key: split_of(key, table)) if table else None,
                    prior=None if previous is None else
                    (lambda part: previous.take(trusted[part]) if part in trusted else None))
        if feed is not None:
            feed.drain()
    return stats, listed, shards


def _hf_card(shards: HFWriter, run: _Run, named: Sequence[object], *, command: str | None,
             given: dict[str, Any]) -> None:
    """``hf/README.md``, with the :func:`generate` call of this run."""
    ds = run.ds
    call = _call_text(named, run.out, {
        "styles": ",".join(run.labels), "variants": run.variants, "seed": run.seed,
        "style_jitter": run.jitter, "size": run.size, "line_width": run.line_width,
        "layout": given["layout"], "limit": given["limit"], "shuffle": given["shuffle"],
        "colors": given["colors"], "segmenter": run.segmenter, "save_fields": run.save_fields,
        "format": run.format, "shard_size": run.shard_size, **ds.changed,
        **({"splits": ds.splits} if ds.split_table else {}),
        **({"license": ds.license} if ds.license != DatasetSettings().license else {}),
        **run.overrides})
    shards.card(styles=run.labels, variants=run.variants, seed=run.seed, call=call,
                command=command)


def _stale(out: Path, listed: set[str], parts: set[Path], *, prune: bool,
           log: Callable[[str], object]) -> int:
    """Report (with ``prune``: remove) the outputs and parts of an earlier run that this
    run's manifest does not list; returns their count.
    """
    stale = [p for d in STALE_FOLDERS if (out / d).is_dir()
             for p in sorted((out / d).rglob("*")) if p.is_file() and not p.is_symlink()
             and p.relative_to(out).as_posix() not in listed]
    if (out / "parts").is_dir():
        stale += [p for p in sorted((out / "parts").rglob("*.parquet")) if p not in parts]
    if not stale:
        return 0
    if not prune:
        log(f"texsketch generate: {len(stale)} file(s) of an earlier run are not in this "
            f"run's manifest (e.g. {stale[0].relative_to(out).as_posix()}); --prune removes "
            "them")
        return len(stale)
    for p in stale:
        p.unlink(missing_ok=True)
    for d in (*STALE_FOLDERS, "parts"):  # folders left empty, deepest first
        if (out / d).is_dir():
            for q in sorted((out / d).rglob("*"), key=lambda q: -len(q.parts)):
                if q.is_dir() and not any(q.iterdir()):
                    q.rmdir()
    log(f"texsketch generate: pruned {len(stale)} file(s) of an earlier run")
    return len(stale)


def _call_text(inputs: Sequence[object], out: Path, params: dict[str, Any]) -> str:
    """The :func:`generate` call with ``params`` that differ from its defaults."""
    sig = inspect.signature(generate).parameters
    shown = [repr([str(i) for i in inputs]), repr(str(out))]
    for k, v in params.items():
        if k in sig and sig[k].default is not inspect.Parameter.empty and (
                sig[k].default == v or (k == "styles" and v == ",".join(sig[k].default))):
            continue
        shown.append(f"{k}={v!r}")
    return "from texsketch.dataset import generate\n\ngenerate(" + ", ".join(shown) + ")"


def _run_all(client: Client, tasks: list[dict[str, Any]],
             window: int = 512) -> Generator[dict[str, Any], None, None]:
    """Results of ``run_task`` over ``tasks`` as they complete, at most ``window`` in flight."""
    distributed = require("distributed", purpose=PURPOSE)
    pending = iter(tasks)
    ac = distributed.as_completed()
    meta: dict[Any, tuple[Any, dict[str, Any]]] = {}  # future key -> (future, task)

    def submit(n: int) -> None:
        for task in pending:
            f = client.submit(run_task, task, pure=False)
            meta[f.key] = f, task
            ac.add(f)
            n -= 1
            if n <= 0:
                return

    submit(window)
    try:
        for f in ac:
            _, task = meta.pop(f.key)
            try:
                res = f.result()
            except Exception as e:  # noqa: BLE001 - a worker died on this input (e.g. memory)
                inp = Input(**task["input"])
                res = {"status": "failed", "id": inp.id, "key": inp.key, "source": inp.display,
                       "error": f"{type(e).__name__}: {str(e).splitlines()[0] if str(e) else ''}"}
            f.release()
            submit(1)
            yield res
    finally:  # a run stopped early (a worker that cannot see, ^C) leaves nothing queued
        if meta:
            client.cancel([f for f, _ in meta.values()])
            meta.clear()
