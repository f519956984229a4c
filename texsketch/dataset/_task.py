"""One task: one input through every style × variant, run in a Dask worker.

A task reads its input from its path, writes every file atomically, then its manifest
part (the rows: paths, hashes, sizes, parameters); it returns only its id and output
count, never arrays. A task whose part is already on disk with the same configuration
and whose files still have the sizes the part records is skipped (with ``verify``: whose
files still hash to what it says), so a resumed run redoes only what was lost. The part
is written after every file it lists, so a file of the recorded size is the file that
was written, unless something else changed it in place (``--verify`` finds that).
"""

from __future__ import annotations

import contextlib
import json
import os
import stat
import threading
import time
import traceback
import zipfile
from pathlib import Path
from typing import Any

import cv2
import numpy as np

from .. import __version__
from ..errors import InputError
from ..io import atomic_path, save_image
from ..memory import tune_malloc
from ..pipeline import Result, colorize
from ..seeds import derive_seed
from ..styles import Style, sample_style
from ._augment import augment_sketch, degrade_input
from ._cluster import DASK_TRIM, worker_sees
from ._inputs import Input, load_input
from ._jitter import jitter_style
from ._manifest import FILE_KINDS, STAGES, plan_json, read_part, sha256_file, write_table
from ._samples import fit_sketch
from ._settings import DatasetSettings

__all__ = ["run_task", "output_paths"]

#: Per-process bound on concurrent VLM planning (``--vlm-concurrency``).
_VLM_GATE: dict[int, threading.BoundedSemaphore] = {}
_GATE_LOCK = threading.Lock()


def _gate(n: int) -> threading.BoundedSemaphore:
    with _GATE_LOCK:
        if n not in _VLM_GATE:
            _VLM_GATE[n] = threading.BoundedSemaphore(n)
        return _VLM_GATE[n]


def _prepare_worker() -> None:
    """One thread per worker: OpenCV's pool off (BLAS is pinned by the environment), and
    glibc's malloc thresholds for image work (:func:`texsketch.memory.tune_malloc`; Dask's
    own ``MALLOC_TRIM_THRESHOLD_`` default is not the user's choice).
    """
    if cv2.getNumThreads() != 1:
        cv2.setNumThreads(1)
    tune_malloc(ignore=[DASK_TRIM])


def output_paths(input_id: str, style: str, variant: int, *, per_variant: bool = False,
                 degraded: bool = False) -> dict[str, str | None]:
    """Relative paths of one output's files (``fields`` only when saved).

    With aligned augmentations (``per_variant``) each variant has its own sketch and
    label map (``sketches/ID_vK.png``); with model-input augmentations (``degraded``)
    the degraded input is ``inputs/ID_vK.png`` (else None).
    """
    v = f"{input_id}_v{variant}"
    own = v if per_variant else input_id
    return {"sketch": f"sketches/{own}.png", "labels": f"labels/{own}.png",
            "color": f"color/{style}/{v}.png", "flat": f"flat/{style}/{v}.png",
            "fields": f"fields/{style}/{v}.npz",
            "input": f"inputs/{v}.png" if degraded else None}


#: The descriptor arrays an output's ``.npz`` holds (with ``labels`` and ``light_angle``).
FIELD_ARRAYS = ("dist", "dist_global", "dist_interior", "distance", "curv", "shadow", "dir",
                "nearest")


def save_npz(path: Path, arrays: dict[str, Any]) -> None:
    """``np.savez_compressed`` with fixed zip timestamps: same arrays, same bytes."""
    with atomic_path(path) as tmp, zipfile.ZipFile(tmp, "w", zipfile.ZIP_DEFLATED) as zf:
        for name, arr in arrays.items():
            info = zipfile.ZipInfo(f"{name}.npy", date_time=(1980, 1, 1, 0, 0, 0))
            info.compress_type = zipfile.ZIP_DEFLATED
            with zf.open(info, "w", force_zip64=True) as f:
                np.lib.format.write_array(f, np.asanyarray(arr), allow_pickle=False)


def _save_fields(path: Path, res: Result, labels: np.ndarray) -> None:
    """An output's descriptor fields as ``.npz`` (:data:`FIELD_ARRAYS`, labels, angle)."""
    save_npz(path, {**{k: getattr(res.fields, k) for k in FIELD_ARRAYS}, "labels": labels,
                    "light_angle": np.float64(res.fields.light_angle)})


def part_path(out: Path, input_id: str) -> Path:
    return out / "parts" / f"{input_id}.parquet"


def _finished(out: Path, inp: Input, config: str, verify: bool = False) -> list[dict] | None:
    """The part's rows if it matches this configuration and every file is intact: of the
    recorded size, or with ``verify`` (or a part without sizes) of the recorded sha256.
    """
    p = part_path(out, inp.id)
    if not p.is_file():
        return None
    rows = read_part(p)
    if not rows or any((r["config"], r["input_key"], r["source"]) != (config, inp.key, inp.display)
                       for r in rows):
        return None
    checked = {}
    for r in rows:
        for k in FILE_KINDS:
            rel = r.get(f"{k}_path")
            if rel is None:
                continue
            if rel not in checked:
                checked[rel] = _intact(out / rel, r[f"sha256_{k}"], r.get(f"size_{k}"), verify)
            if not checked[rel]:
                return None
    return rows


def _intact(f: Path, sha256: str, size: int | None, verify: bool) -> bool:
    try:
        st = f.stat()
    except OSError:
        return False
    if not stat.S_ISREG(st.st_mode) or (size is not None and st.st_size != size):
        return False
    return (size is not None and not verify) or sha256_file(f) == sha256


def run_task(task: dict) -> dict:
    """Process one input; returns ``{"status": "done"|"skipped"|"failed", ...}``: the
    input's id and output count (its rows are in its part), or the error; or
    ``"unseen"`` (nothing done) when this worker cannot see the folders of the run's
    probe (``task["probe"]``, see :func:`texsketch.dataset._cluster.visibility`).
    """
    inp = Input(**task["input"])
    out = Path(task["out"])
    problem = worker_sees(task["probe"]) if task.get("probe") else None
    if problem:  # a worker that joined after the run's check, on another file system
        return {"status": "unseen", "id": inp.id, "worker": _worker_address(), "error": problem}
    try:
        _prepare_worker()
        rows = _finished(out, inp, task["config"], task.get("verify", False))
        if rows is not None:
            return {"status": "skipped", "id": inp.id, "outputs": len(rows)}
        t0 = time.perf_counter()
        rows = _generate(inp, out, task)
        return {"status": "done", "id": inp.id, "outputs": len(rows),
                "seconds": time.perf_counter() - t0}
    except Exception as e:  # noqa: BLE001 - a bad input is recorded, never fatal to the run
        msg = str(e).splitlines()[0] if str(e) else type(e).__name__
        if inp.resolved:  # name the input as the user gave it
            msg = msg.replace(inp.resolved, inp.source)
        if not isinstance(e, InputError):
            msg = f"{type(e).__name__}: {msg}"
        failure = {"status": "failed", "id": inp.id, "key": inp.key, "source": inp.display,
                   "error": msg}
        if not isinstance(e, InputError):
            failure["traceback"] = traceback.format_exc(limit=8)
        return failure


def _worker_address() -> str:
    """The address of the Dask worker running this task (its pid outside Dask)."""
    try:
        from distributed import get_worker

        return str(get_worker().address)
    except (ImportError, ValueError):
        return f"pid {os.getpid()}"


def _sketch(inp: Input, task: dict[str, Any]) -> np.ndarray:
    """The input loaded and fitted to ``size`` (``--fit``)."""
    size, fit = task["size"], task["dataset"].fit
    if size is None or fit == "long" or inp.offset is not None:  # drawings are square
        img = load_input(inp, size=size, line_width=task["line_width"])
    elif fit == "pad":
        img = load_input(inp, size=size)
    else:  # crop / resize need the short side: read at most 8 N on the long side
        img = load_input(inp, size=size * CROP_READ, upsample=False)
    return img if size is None else fit_sketch(img, size, fit)


#: The most regions a dataset's label mask holds (a 16-bit PNG, as every decoder reads it).
MAX_MASK_LABEL = 65535


def mask_bits(labels: np.ndarray, mode: str, *, name: str = "labels") -> int:
    """8 or 16: the bit depth a label map is written with (``mask_bits`` setting).

    More than :data:`MAX_MASK_LABEL` regions is an :class:`InputError` naming ``name``:
    written as 16 bits, the labels would wrap around and silently merge regions.
    """
    top = int(labels.max()) if labels.size else 0
    if top > MAX_MASK_LABEL:
        raise InputError(f"{name}: {top} regions, more than the {MAX_MASK_LABEL} a 16-bit "
                         "mask holds; raise --min-area")
    return 8 if mode == "auto" and top < 256 else 16


#: ``--fit crop|resize`` read images with a long side of at most this × N.
CROP_READ = 8


class _Sample:
    """One variant's sketch (aligned augmentations applied), its regions and model input."""

    def __init__(self, sketch: np.ndarray, record: dict[str, Any]) -> None:
        self.sketch, self.record = sketch, record
        self.regions: Any = None
        self.hashes: dict[str, str | None] = {}
        self.bits = 16


def _generate(inp: Input, out: Path, task: dict) -> list[dict]:
    written: list[Path] = []
    sizes: dict[str, int] = {}  # relative path -> bytes, of every file written

    def save(rel: str | None, array) -> str:
        path = out / str(rel)
        save_image(path, array)
        written.append(path)
        sizes[str(rel)] = path.stat().st_size
        return sha256_file(path)

    try:
        ds: DatasetSettings = task["dataset"]
        img = _sketch(inp, task)
        options = dict(task["options"])
        if inp.category is not None and task["category_hint"]:
            options["category"] = inp.category
        colors = task["colors"]
        gate = _gate(task["vlm_concurrency"]) if task["vlm"] else None
        samples: dict[int, _Sample] = {}
        inputs: dict[int, tuple[str, dict[str, Any]]] = {}  # variant -> (sha256, draws)
        rows = []
        for style_name, style in input_styles(task["styles"], ds, task["seed"], inp.key):
            for v in range(task["variants"]):
                aug_seed = derive_seed(task["seed"], inp.key, "augment", v)
                key = v if ds.aligned else 0  # one segmentation serves every unchanged sketch
                if key not in samples:
                    samples[key] = _Sample(*augment_sketch(img, ds, aug_seed))
                sample = samples[key]
                seed = derive_seed(task["seed"], inp.key, style_name, v)
                st = jitter_style(style, derive_seed(seed, "style-jitter"), task["jitter"])
                with gate if gate is not None else contextlib.nullcontext():
                    res = colorize(sample.sketch, style=st, seed=seed,
                                   segmenter=task["segmenter"], colors=colors,
                                   regions=sample.regions, **options)
                if sample.regions is None:  # segmentation has no seed: one per sketch
                    sample.regions = res.regions
                    if len(sample.regions) == 0:
                        raise InputError(f"{inp.display}: no closed regions found")
                regions = sample.regions
                paths = output_paths(inp.id, style_name, v, per_variant=ds.aligned,
                                     degraded=ds.degraded)
                hashes: dict[str, str | None] = {}
                if not sample.hashes:
                    sample.hashes["sketch"] = save(paths["sketch"], res.sketch)
                    sample.bits = mask_bits(regions.labels, ds.mask_bits, name=inp.display)
                    sample.hashes["labels"] = save(
                        paths["labels"],
                        regions.labels.astype(np.uint8 if sample.bits == 8 else np.uint16))
                hashes.update(sample.hashes)
                record = dict(sample.record)
                hashes["input"] = None
                if ds.degraded:
                    if v not in inputs:  # one model input per variant, shared by the styles
                        degraded, drawn = degrade_input(res.sketch, ds, aug_seed)
                        inputs[v] = save(paths["input"], degraded), drawn
                    hashes["input"] = inputs[v][0]
                    record.update(inputs[v][1])
                hashes["color"] = save(paths["color"], res.image)
                hashes["flat"] = save(paths["flat"], res.flat)
                recorded: dict[str, str | None] = dict(paths)
                if task["save_fields"]:
                    path = out / str(paths["fields"])
                    _save_fields(path, res, regions.labels)
                    written.append(path)
                    sizes[str(paths["fields"])] = path.stat().st_size
                    hashes["fields"] = sha256_file(path)
                else:
                    recorded["fields"] = None
                    hashes["fields"] = None
                row = _row(inp, task, style_name, v, seed, res, recorded, hashes, __version__)
                row["augment"] = json.dumps(record, sort_keys=True) if record else None
                row["mask_bits"] = sample.bits
                for k in FILE_KINDS:
                    row[f"size_{k}"] = sizes.get(str(recorded[k])) if recorded[k] else None
                rows.append(row)
        write_table(rows, part_path(out, inp.id))
        return rows
    except BaseException:
        for p in written:  # no orphans of a failed input (finished inputs are untouched)
            p.unlink(missing_ok=True)
        raise


def input_styles(styles: list[tuple[str, Style]], ds: DatasetSettings, seed: int,
                 key: str) -> list[tuple[str, Style]]:
    """The ``(label, Style)`` pairs one input is rendered in.

    The run's styles, or with ``ds.style_sampler`` the input's own draws: style ``k``
    (label ``sampled<k>``) is :func:`texsketch.styles.sample_style` of family
    ``k mod len(families)`` with ``numpy.random.default_rng(derive_seed(seed, key,
    "style-sampler", k))``, so it is reproducible from the run's seed and the input key.
    """
    fams = ds.sampler_families
    if not fams:
        return styles
    return [(f"sampled{k}", sample_style(
        np.random.default_rng(derive_seed(seed, key, "style-sampler", k)), fams[k % len(fams)]))
        for k in range(ds.styles_per_input)]


def _row(inp: Input, task: dict[str, Any], style_name: str, v: int, seed: int, res: Result,
         paths: dict[str, str | None], hashes: dict[str, str | None],
         version: str) -> dict[str, Any]:
    h, w = res.sketch.shape
    row = {
        "output_id": f"{inp.id}/{style_name}/v{v}", "input_id": inp.id, "input_key": inp.key,
        "source": inp.display, "category": inp.category, "style": style_name, "variant": v,
        "seed": seed, "jitter": float(task["jitter"]), "width": w, "height": h,
        "n_regions": len(res.regions), "light_angle": float(res.fields.light_angle),
        "segmenter": task["segmenter"], "colors_method": res.plan.method,
        "plan": plan_json(res.plan), "texsketch_version": version, "config": task["config"],
    }
    for k in FILE_KINDS:
        row[f"{k}_path"] = paths[k]
        row[f"sha256_{k}"] = hashes[k]
    for s in STAGES:
        row[f"time_{s}"] = float(res.timings.get(s, 0.0))
    for k, val in res.style.flat_params().items():
        if k not in ("name", "description"):
            row[f"param_{k}"] = list(val) if isinstance(val, tuple) else val
    return row
