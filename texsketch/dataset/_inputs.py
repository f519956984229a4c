"""Inputs of a dataset run: files, folders, globs, list files and the layouts of the
sketch collections users have (TU-Berlin, ImageNet-Sketch, QuickDraw, class-per-folder).

Discovery happens in the driver and yields small :class:`Input` records; the workers
read the pixels themselves from the paths (tasks never carry image arrays).
"""

from __future__ import annotations

import dataclasses
import glob
import json
import os
import re
import struct
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path

import cv2
import numpy as np

from ..errors import InputError
from ..io import IMAGE_EXTS, load_sketch, parse_json
from ..memory import BASELINE_BYTES, BYTES_PER_PIXEL, budget, check_memory, max_pixels
from ..seeds import derive_seed, input_key

__all__ = ["Input", "LAYOUTS", "discover", "read_class_map", "load_input",
           "rasterize_strokes"]

#: Extensions of list files (one input path per line, ``#`` comments).
LIST_EXTS = frozenset({".txt", ".lst", ".list"})
#: Folder layouts :func:`discover` understands.
LAYOUTS = ("auto", "files", "class-folders", "tu-berlin", "imagenet-sketch", "quickdraw")
#: Long side of rasterised QuickDraw drawings when ``size`` is not given, px.
QUICKDRAW_SIZE = 256
#: Largest ``size`` (long side of a normalised sketch, px) of generate and the rasteriser.
MAX_SIZE = 8192
#: QuickDraw line width at :data:`QUICKDRAW_SIZE`, px (scaled with the size).
QUICKDRAW_WIDTH = 3.0
_WNID = re.compile(r"^n\d{8}$")


@dataclass(frozen=True)
class Input:
    """One input sketch of a dataset run, as :func:`discover` finds it.

    Parameters
    ----------
    key : str
        Its identity for seeds (:func:`texsketch.seeds.input_key` of the path, or
        ``word/key_id`` of a QuickDraw drawing), unique within a run.
    source : str
        The file the worker reads (an image, or an ``.ndjson`` file).
    category : str or None
        Class name from the layout (folder name, mapped wnid, QuickDraw word): the
        colour planner's ``category`` hint.
    offset : int or None
        Byte offset of the drawing in a QuickDraw ``.ndjson`` (its line) or ``.bin`` file
        (its record).
    resolved : str or None
        The absolute path of ``source``, set by :func:`texsketch.dataset.generate`
        before the input is sent to a worker (whose working folder may differ); the
        worker reads it, messages and the manifest keep ``source`` as given.

    Examples
    --------
    >>> inp = Input(key="cat/4503", source="cat.ndjson", category="cat", offset=120)
    >>> inp.id, inp.display
    ('cat/4503', 'cat.ndjson:120')
    """

    key: str
    source: str
    category: str | None = None
    offset: int | None = None
    resolved: str | None = None

    @property
    def id(self) -> str:
        """The key as a relative path: ``[A-Za-z0-9_-]`` components joined by ``/``."""
        parts = [re.sub(r"[^A-Za-z0-9_-]+", "_", p).strip("_") or "_"
                 for p in self.key.split("/") if p]
        return "/".join(parts) or "_"

    @property
    def file(self) -> str:
        """The path a worker reads: ``resolved`` when set, else ``source``."""
        return self.resolved or self.source

    @property
    def display(self) -> str:
        """The source as users name it (``file.ndjson:OFFSET`` for a drawing)."""
        return self.source if self.offset is None else f"{self.source}:{self.offset}"


def read_class_map(path: str | os.PathLike[str]) -> dict[str, str]:
    r"""Class names by wnid (folder name) from a mapping file.

    Parameters
    ----------
    path : str or path-like
        ``LOC_synset_mapping.txt``-style text (``n01440764 tench, Tinca tinca``: the
        first comma-separated name is kept), a JSON object ``{"n01440764": "tench"}`` or
        Keras' ``imagenet_class_index.json`` (``{"0": ["n01440764", "tench"]}``).

    Returns
    -------
    dict of str to str
        Folder name (wnid) → class name, underscores replaced by spaces.

    Raises
    ------
    InputError
        A missing, malformed or empty file (one line naming it).

    Examples
    --------
    >>> import tempfile
    >>> with tempfile.TemporaryDirectory() as tmp:
    ...     path = Path(tmp) / "LOC_synset_mapping.txt"
    ...     _ = path.write_text("n01440764 tench, Tinca tinca\nn02102040 English_springer\n")
    ...     read_class_map(path)
    {'n01440764': 'tench', 'n02102040': 'English springer'}
    """
    p = Path(path)
    if not p.is_file():
        raise InputError(f"--class-map: no such file {str(p)!r}")
    text = p.read_text("utf-8", errors="replace")
    out: dict[str, str] = {}
    if p.suffix.lower() == ".json":
        data = parse_json(text, name=str(p))
        if not isinstance(data, dict):
            raise InputError(f"{p}: expected a JSON object mapping wnid to name")
        for k, v in data.items():
            if isinstance(v, str):
                out[str(k)] = v
            elif isinstance(v, list) and len(v) == 2 and all(isinstance(x, str) for x in v):
                out[v[0]] = v[1]
            else:
                raise InputError(f"{p}: entry {k!r} is neither a name nor [wnid, name]")
    else:
        for n, line in enumerate(text.splitlines(), 1):
            line = line.strip()
            if not line or line.startswith("#"):
                continue
            wnid, _, names = line.partition(" ")
            name = names.split(",")[0].strip()
            if not name:
                raise InputError(f"{p}:{n}: expected 'WNID name[, name...]', got {line!r}")
            out[wnid] = name
    if not out:
        raise InputError(f"{p}: the class map is empty")
    return {k: v.replace("_", " ") for k, v in out.items()}


def _images(folder: Path) -> list[Path]:
    """Image files under ``folder``, and folders named like one (``dir.png/``): those
    are inputs too, so that the worker records them in ``failures.jsonl`` instead of the
    run dropping them silently.
    """
    return sorted(q for q in folder.rglob("*")
                  if q.suffix.lower() in IMAGE_EXTS and (q.is_file() or q.is_dir())
                  and not any(part.startswith(".") for part in q.relative_to(folder).parts))


def _file(path: Path, category: str | None = None) -> Input:
    return Input(key=input_key(path), source=str(path), category=category)


def _relative(path: Path, root: Path) -> Input:
    """An image of a plain folder, keyed by its path below the folder given (without the
    extension): renaming or moving that folder keeps every key, so every output.
    """
    return Input(key=path.relative_to(root).with_suffix("").as_posix(), source=str(path))


def _quickdraw(path: Path) -> list[Input]:
    """One input per drawing line of a QuickDraw ``.ndjson`` file (raw or simplified)."""
    out = []
    with open(path, "rb") as f:
        offset, n = 0, 0
        for line in f:
            n += 1
            start, offset = offset, offset + len(line)
            if not line.strip():
                continue
            try:
                rec = json.loads(line)
                word = str(rec["word"])
                key = f"{word}/{rec.get('key_id', f'{path.stem}-{n}')}"
            except (ValueError, KeyError, TypeError, RecursionError):  # the worker reports it
                word, key = None, f"{path.stem}/line{n}"
            out.append(Input(key=key, source=str(path), category=word, offset=start))
    return out


#: The head of one drawing of QuickDraw's binary format (little-endian): key_id uint64,
#: countrycode 2 bytes, recognized uint8, timestamp uint32, n_strokes uint16; each stroke
#: then n_points uint16, x uint8[n_points], y uint8[n_points].
BIN_HEAD = struct.Struct("<Q2sBIH")
_U16 = struct.Struct("<H")


def _bin_record(data: bytes | memoryview, start: int) -> tuple[int, list[list[list[int]]], int]:
    """(key_id, strokes as [[xs], [ys]], end offset) of the record at ``start``.

    Raises ValueError for a record cut short.
    """
    if start + BIN_HEAD.size > len(data):
        raise ValueError("truncated record head")
    key_id, _, _, _, n_strokes = BIN_HEAD.unpack_from(data, start)
    at = start + BIN_HEAD.size
    strokes = []
    for _ in range(n_strokes):
        if at + 2 > len(data):
            raise ValueError("truncated stroke")
        (n,) = _U16.unpack_from(data, at)
        at += 2
        if at + 2 * n > len(data):
            raise ValueError("truncated stroke")
        strokes.append([list(data[at:at + n]), list(data[at + n:at + 2 * n])])
        at += 2 * n
    return key_id, strokes, at


def _quickdraw_bin(path: Path) -> list[Input]:
    """One input per drawing of a QuickDraw binary ``.bin`` file (the word is its name)."""
    data = memoryview(path.read_bytes())
    word, out, at, n = path.stem, [], 0, 0
    while at < len(data):
        n += 1
        try:
            key_id, _, end = _bin_record(data, at)
        except ValueError:  # the worker reports the record cut short
            out.append(Input(key=f"{word}/record{n}", source=str(path), category=word,
                             offset=at))
            break
        out.append(Input(key=f"{word}/{key_id}", source=str(path), category=word, offset=at))
        at = end
    return out


def _class_folders(root: Path, class_map: Mapping[str, str]) -> list[Input]:
    out = []
    for q in _images(root):
        rel = q.relative_to(root).parts
        cat = rel[0] if len(rel) > 1 else None
        out.append(_file(q, class_map.get(cat, cat) if cat else None))
    return out


def _detect(root: Path) -> str:
    if (root / "png").is_dir() and any(p.is_dir() for p in (root / "png").iterdir()):
        return "tu-berlin"
    if (root / "sketch").is_dir() and any(_WNID.match(p.name) for p in (root / "sketch").iterdir()):
        return "imagenet-sketch"
    if any(root.rglob("*.ndjson")) or any(root.rglob("*.bin")):
        return "quickdraw"
    subdirs = [p for p in root.iterdir() if p.is_dir() and not p.name.startswith(".")]
    top_images = [p for p in root.iterdir() if p.suffix.lower() in IMAGE_EXTS]
    return "class-folders" if subdirs and not top_images else "files"


def _folder(root: Path, layout: str, class_map: Mapping[str, str]) -> list[Input]:
    if layout == "auto":
        layout = _detect(root)
    if layout == "tu-berlin":  # png/<category>/<n>.png
        base = root / "png" if (root / "png").is_dir() else root
        return _class_folders(base, class_map)
    if layout == "imagenet-sketch":  # sketch/<wnid>/*.JPEG
        base = root / "sketch" if (root / "sketch").is_dir() else root
        return _class_folders(base, class_map)
    if layout == "class-folders":
        return _class_folders(root, class_map)
    if layout == "quickdraw":
        return [i for f in sorted(root.rglob("*.ndjson")) for i in _quickdraw(f)] + [
            i for f in sorted(root.rglob("*.bin")) for i in _quickdraw_bin(f)]
    return [_relative(q, root) for q in _images(root)]


def _expand(arg: str, layout: str, class_map: Mapping[str, str], *,
            from_list: bool) -> list[Input]:
    if glob.has_magic(arg):
        hits = sorted(glob.glob(arg, recursive=True))
        if not hits:
            raise InputError(f"{arg}: the pattern matches nothing")
        return [i for h in hits for i in _expand(h, layout, class_map, from_list=from_list)]
    p = Path(arg)
    if p.is_dir():
        found = _folder(p, layout, class_map)
        if not found:
            raise InputError(f"{p}: the folder holds no sketches (layout {layout})")
        return found
    if p.suffix.lower() == ".ndjson" and p.is_file():
        return _quickdraw(p)
    if p.suffix.lower() == ".bin" and p.is_file():
        return _quickdraw_bin(p)
    if p.suffix.lower() in LIST_EXTS and p.is_file() and not from_list:
        out = []
        for line in p.read_text("utf-8", errors="replace").splitlines():
            line = line.strip()
            if line and not line.startswith("#"):
                q = Path(line) if Path(line).is_absolute() else p.parent / line
                out.extend(_expand(str(q), layout, class_map, from_list=True))
        return out
    if not p.exists() and not from_list:
        raise InputError(f"{p}: no such file or folder")
    return [_file(p)]  # a missing or unreadable entry of a list file fails in its worker


def discover(sources: Iterable[str | os.PathLike[str]], *, layout: str = "auto",
             class_map: Mapping[str, str] | str | os.PathLike[str] | None = None,
             limit: int | None = None, shuffle: bool = False, seed: int = 0,
             exclude: str | os.PathLike[str] | None = None) -> list[Input]:
    """Every input of a run, with unique keys, in a deterministic order.

    Parameters
    ----------
    sources : iterable of str or path
        Image files, folders (searched recursively), glob patterns, QuickDraw
        ``.ndjson`` (one JSON drawing a line) and binary ``.bin`` files (the word is the
        file's name), and list files (``.txt``/``.lst``/``.list``: one path per line,
        relative to the list file).
    layout : str
        How folders are read, one of :data:`LAYOUTS`. ``auto`` recognises TU-Berlin
        (``png/<category>/``), ImageNet-Sketch (``sketch/<wnid>/``), folders holding
        QuickDraw ``.ndjson``/``.bin`` files, class-per-folder trees (only sub-folders
        at the top) and otherwise plain folders of images (no category).
    class_map : dict or str or path-like, optional
        Folder name (e.g. wnid) → class name, or a file :func:`read_class_map` reads.
    limit : int, optional
        Keep at most this many inputs (after shuffling).
    shuffle : bool
        Shuffle (seeded by ``seed``) before ``limit``: a random subset.
    seed : int
        The run's seed.
    exclude : str or path-like, optional
        A folder whose files are not inputs: the dataset being written, when it lies
        inside an input folder.

    Returns
    -------
    list of Input
        An image of a plain folder is keyed by its path below the folder given, without
        the extension (``sketches/a/house.png`` given ``sketches/`` → ``a/house``), so
        renaming the folder changes no key and no output; a file given by itself (or by
        a glob or a list) by its folder's name and stem (``sketches/house``); a layout's
        image by its class folder and stem (``cat/1``). Keys that collide (``a/x/1.png``
        and ``b/x/1.png`` both give ``x/1``) get a ``_dupN`` suffix in the sorted
        order, so they stay distinct and stable.

    Examples
    --------
    A TU-Berlin tree, ``png/<category>/<n>.png`` (only names are read here; the
    workers read the pixels):

    >>> import tempfile
    >>> with tempfile.TemporaryDirectory() as tmp:
    ...     for rel in ("png/cat/1.png", "png/cat/2.png", "png/dog/1.png"):
    ...         (Path(tmp) / rel).parent.mkdir(parents=True, exist_ok=True)
    ...         _ = (Path(tmp) / rel).write_bytes(b"")
    ...     [(i.key, i.category) for i in discover([tmp])]
    [('cat/1', 'cat'), ('cat/2', 'cat'), ('dog/1', 'dog')]
    """
    if layout not in LAYOUTS:
        raise InputError(f"layout: unknown {layout!r}; valid: {', '.join(LAYOUTS)}")
    if limit is not None and (isinstance(limit, bool) or not isinstance(limit, int) or limit < 1):
        raise InputError(f"limit: expected a positive integer, got {limit!r}")
    names: Mapping[str, str] = (
        {} if class_map is None else class_map if isinstance(class_map, Mapping)
        else read_class_map(class_map))
    found: list[Input] = []
    for s in sources:
        found.extend(_expand(str(s), layout, names, from_list=False))
    if exclude is not None:
        root = Path(exclude).resolve()
        found = [i for i in found if not Path(i.source).resolve().is_relative_to(root)]
    if not found:
        raise InputError("no inputs given")
    # unique keys, assigned in a canonical order so they do not depend on argument order
    found.sort(key=lambda i: (i.key, i.source, -1 if i.offset is None else i.offset))
    unique: list[Input] = []
    keys: set[str] = set()
    ids: set[str] = set()
    files: set = set()
    for inp in found:
        where = (str(Path(inp.source).resolve()), inp.offset)
        if where in files:  # the same file (or drawing) reached twice
            continue
        files.add(where)
        cand, n = inp, 1
        while cand.key in keys or cand.id in ids:
            n += 1
            cand = dataclasses.replace(inp, key=f"{inp.key}_dup{n}")
        keys.add(cand.key)
        ids.add(cand.id)
        unique.append(cand)
    if shuffle:
        rng = np.random.default_rng(derive_seed(seed, "shuffle"))
        unique = [unique[i] for i in rng.permutation(len(unique))]
    return unique[:limit] if limit else unique


# --- reading one input (in the worker) -------------------------------------------------------
def check_size(size: object) -> int:
    """Check a ``size`` (the long side every sketch is resampled to) before any work.

    Parameters
    ----------
    size : int
        The side, px.

    Returns
    -------
    int
        ``size``, an integer in [8, :data:`MAX_SIZE`] whose sketches the most demanding
        stage of the pipeline processes within the memory budget.

    Raises
    ------
    InputError
        One line: outside the range, or (naming the largest size that fits) over the
        budget.

    Examples
    --------
    >>> check_size(512)
    512
    >>> check_size(30000)
    Traceback (most recent call last):
    ...
    texsketch.errors.InputError: size: expected an integer in [8, 8192], got 30000
    """
    if isinstance(size, bool) or not isinstance(size, int | np.integer) \
            or not 8 <= size <= MAX_SIZE:
        raise InputError(f"size: expected an integer in [8, {MAX_SIZE}], got {size!r}")
    worst = max(BYTES_PER_PIXEL, key=BYTES_PER_PIXEL.__getitem__)
    if int(size) ** 2 > max_pixels(worst):
        need = BASELINE_BYTES + int(size) ** 2 * BYTES_PER_PIXEL[worst]
        fits = int(max_pixels(worst) ** 0.5)
        raise InputError(
            f"size: {size} px sketches need about {need / 2**30:.1f} GiB to {worst}, above "
            f"the memory budget of {budget() / 2**30:.1f} GiB; use a size of at most {fits} "
            "(or raise TEXSKETCH_MEMORY_BUDGET)")
    return int(size)


def rasterize_strokes(strokes: Iterable[Sequence[Sequence[float]]], *,
                      size: int = QUICKDRAW_SIZE, width: float | None = None,
                      margin: float = 0.06) -> np.ndarray:
    """Draw QuickDraw strokes as an anti-aliased sketch, ``(size, size) float32``.

    Parameters
    ----------
    strokes : list of [xs, ys] or [xs, ys, ts]
        The ``drawing`` of a QuickDraw record (raw or simplified).
    size : int
        Side of the square canvas, px; the drawing is scaled to fit inside ``margin``.
    width : float, optional
        Line width, px (default :data:`QUICKDRAW_WIDTH` scaled to ``size``).
    margin : float
        Paper around the drawing, as a fraction of ``size`` on each side.

    Returns
    -------
    (size, size) ndarray of float32
        The sketch in [0, 1], 1 = paper white.

    Examples
    --------
    >>> img = rasterize_strokes([[[0, 100], [0, 100]]], size=64)
    >>> img.shape, float(img.min()) < 0.1, float(img[0, -1])
    ((64, 64), True, 1.0)
    """
    check_size(size)
    check_memory("load", (size, size), name=f"size {size}",
                 extra_bytes=(4 * size) ** 2)  # the 4x supersampled canvas
    width = QUICKDRAW_WIDTH * size / QUICKDRAW_SIZE if width is None else float(width)
    if not np.isfinite(width) or width <= 0:
        raise InputError(f"line width: expected a positive number, got {width!r}")
    try:
        lines = [np.stack([np.asarray(s[0], np.float64), np.asarray(s[1], np.float64)], 1)
                 for s in strokes]
    except (TypeError, ValueError, IndexError) as e:
        raise InputError(f"drawing: expected a list of [xs, ys] strokes ({e})") from None
    lines = [ln for ln in lines if len(ln)]
    if not lines or not all(np.isfinite(ln).all() for ln in lines):
        raise InputError("drawing: no strokes with finite coordinates")
    pts = np.concatenate(lines)
    lo, hi = pts.min(0), pts.max(0)
    ss = 4  # supersampling for anti-aliasing
    inner = size * (1 - 2 * margin)
    scale = inner / max(float((hi - lo).max()), 1e-9)
    offset = (size - (hi - lo) * scale) / 2
    canvas = np.full((size * ss, size * ss), 255, np.uint8)
    thick = max(1, round(width * ss))
    for ln in lines:
        xy = ((ln - lo) * scale + offset) * ss
        q = np.rint(xy * 16).astype(np.int32)  # 4 fractional bits
        if len(q) == 1:
            cv2.circle(canvas, tuple(int(v) for v in q[0]), thick * 8, 0, -1, cv2.LINE_AA, 4)
        else:
            cv2.polylines(canvas, [q.reshape(-1, 1, 2)], False, 0, thick, cv2.LINE_AA, 4)
    small = cv2.resize(canvas, (size, size), interpolation=cv2.INTER_AREA)
    return small.astype(np.float32) / 255.0


def _read_drawing(inp: Input) -> list:
    if inp.source.lower().endswith(".bin"):
        with open(inp.file, "rb") as f:
            f.seek(inp.offset or 0)
            chunk = f.read(1 << 20)  # a drawing is a few KB; a 64 K-point one ~ 256 KB
        try:
            return _bin_record(chunk, 0)[1]
        except ValueError as e:
            raise InputError(f"{inp.display}: not a QuickDraw binary drawing ({e})") from None
    with open(inp.file, "rb") as f:
        f.seek(inp.offset or 0)
        line = f.readline()
    try:
        rec = json.loads(line)
        return rec["drawing"]
    except (ValueError, KeyError, TypeError, RecursionError):
        raise InputError(f"{inp.display}: not a QuickDraw record (expected JSON with a "
                         "'drawing' list)") from None


def load_input(inp: Input, *, size: int | None = None, line_width: float | None = None,
               upsample: bool = True) -> np.ndarray:
    r"""The pixels of one input as a sketch (what a worker does first).

    Parameters
    ----------
    inp : Input
        An image file, or a drawing of a QuickDraw ``.ndjson`` file (rasterised by
        :func:`rasterize_strokes`).
    size : int, optional
        Long side of the result, px: images are down- or upsampled to it; drawings
        are drawn on a canvas this size (default :data:`QUICKDRAW_SIZE`).
    line_width : float, optional
        Line width of a drawing, px (see :func:`rasterize_strokes`).
    upsample : bool
        Whether images smaller than ``size`` are upsampled to it (otherwise ``size``
        only caps the long side).

    Returns
    -------
    (H, W) ndarray of float32
        The sketch in [0, 1], 1 = paper white.

    Examples
    --------
    >>> import tempfile
    >>> record = '{"word": "cat", "key_id": "7", "drawing": [[[0, 90], [0, 60]]]}'
    >>> with tempfile.TemporaryDirectory() as tmp:
    ...     _ = (Path(tmp) / "cat.ndjson").write_text(record + "\n")
    ...     (inp,) = discover([Path(tmp) / "cat.ndjson"])
    ...     sketch = load_input(inp, size=48)
    >>> inp.key, sketch.shape, sketch.dtype
    ('cat/7', (48, 48), dtype('float32'))
    """
    if inp.offset is not None:
        try:
            return rasterize_strokes(_read_drawing(inp), size=size or QUICKDRAW_SIZE,
                                     width=line_width)
        except InputError as e:
            msg = str(e)
            raise InputError(msg if msg.startswith(inp.display) else f"{inp.display}: {msg}") \
                from None
    img = load_sketch(inp.file, max_side=size)
    if size and upsample and max(img.shape) < size:
        h, w = img.shape
        scale = size / max(h, w)
        check_memory("load", (round(h * scale), round(w * scale)), name=inp.display)
        img = cv2.resize(img, (max(1, round(w * scale)), max(1, round(h * scale))),
                         interpolation=cv2.INTER_CUBIC)
        img = np.clip(img, 0.0, 1.0).astype(np.float32)
    return img
