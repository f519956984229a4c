"""Reading a generated dataset back: WebDataset shards, the Hugging Face export, a picture.

What a training script does first, as library functions so the notebook
(``notebooks/08_dataset.ipynb``) and the tests call the same code.
"""

from __future__ import annotations

import json
import os
from collections.abc import Iterable, Iterator, Mapping
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from .._optional import require
from ..errors import InputError
from ..viz import contact_sheet
from ._manifest import PURPOSE
from .decoders import mask_handler

__all__ = ["read_webdataset", "read_hf", "label_image", "pair_sheet"]


def read_webdataset(out: str | os.PathLike[str], split: str | None = None
                    ) -> Iterator[dict[str, Any]]:
    """The samples of a dataset's WebDataset shards, decoded.

    Parameters
    ----------
    out : str or path-like
        The dataset folder (generated with ``format="webdataset"``).
    split : str, optional
        Only this split's shards (``shards/SPLIT/``); default every shard.

    Yields
    ------
    dict
        ``__key__`` (the output id), ``sketch.png``, ``color.png``, ``flat.png`` (and
        ``input.png``) as ``(H, W, 3)`` float arrays in [0, 1], ``mask.png`` as
        ``(H, W) uint16`` labels (:func:`~texsketch.dataset.decoders.mask_handler`) and
        ``json``, the manifest row.

    Raises
    ------
    InputError
        The folder has no shards (of that split).

    Examples
    --------
    >>> batch = list(read_webdataset("data/pairs", split="train"))  # doctest: +SKIP
    >>> batch[0]["mask.png"].dtype, batch[0]["json"]["split"]  # doctest: +SKIP
    (dtype('uint16'), 'train')
    """
    wds = require("webdataset", purpose=PURPOSE)
    root = Path(out) / "shards"
    root = root / split if split else root
    shards = sorted(str(p) for p in root.rglob("shard-*.tar")) if root.is_dir() else []
    if not shards:
        raise InputError(f"{root}: no WebDataset shards (generate with format='webdataset')")
    for sample in wds.WebDataset(shards, shardshuffle=False, empty_check=False).decode(
            mask_handler, "rgb"):
        if isinstance(sample.get("json"), bytes | str):
            sample["json"] = json.loads(sample["json"])
        yield sample


def read_hf(out: str | os.PathLike[str], **kwargs: Any) -> Any:
    """The dataset's Hugging Face export loaded with ``datasets.load_dataset("parquet")``.

    Parameters
    ----------
    out : str or path-like
        The dataset folder (generated with ``format="hf"``).
    **kwargs
        Passed to ``datasets.load_dataset`` (``cache_dir=``, ``split=``, ...).

    Returns
    -------
    datasets.DatasetDict or datasets.Dataset
        One split per ``--splits`` name (``train`` without splits); images decode to PIL.

    Raises
    ------
    InputError
        There is no ``hf/`` export; ``datasets`` is not installed.

    Examples
    --------
    >>> ds = read_hf("data/pairs")  # doctest: +SKIP
    >>> ds["train"][0]["color"].size  # doctest: +SKIP
    (256, 256)
    """
    datasets = require("datasets", purpose="reading the Hugging Face export")
    root = Path(out) / "hf"
    if not (root / "data").is_dir():
        raise InputError(f"{root}: no Hugging Face export (generate with format='hf')")
    return datasets.load_dataset("parquet", data_dir=str(root), **kwargs)


def label_image(labels: NDArray[Any]) -> NDArray[np.uint8]:
    """Region labels as a picture: a fixed random colour per label, white for 0.

    Parameters
    ----------
    labels : (H, W) ndarray of int
        Region ids (0 = no region).

    Returns
    -------
    (H, W, 3) ndarray of uint8
        The picture; the same label has the same colour in every map.

    Examples
    --------
    >>> img = label_image(np.array([[0, 1], [1, 300]]))
    >>> img[0, 0].tolist(), bool((img[0, 1] == img[1, 0]).all()), img.dtype
    ([255, 255, 255], True, dtype('uint8'))
    """
    lab = np.asarray(labels).astype(np.int64)
    if lab.ndim == 3:
        lab = lab[..., 0]
    rng = np.random.default_rng(0)
    palette = rng.integers(40, 230, size=(int(lab.max(initial=0)) + 1, 3)).astype(np.uint8)
    palette[0] = 255
    return palette[lab]


def pair_sheet(samples: Iterable[Mapping[str, Any]], *, n: int = 6,
               tile: int = 160) -> NDArray[np.uint8]:
    """A batch of training pairs as one picture: sketch, model input, colored, mask.

    Parameters
    ----------
    samples : iterable of mapping
        Samples of :func:`read_webdataset`, or rows of :func:`read_hf` (PIL images).
    n : int
        Samples shown (rows).
    tile : int
        Tile size, px.

    Returns
    -------
    (H, W, 3) ndarray of uint8
        One row per sample; the input column only when the dataset has one.

    Examples
    --------
    >>> s = {"sketch": np.ones((8, 8)), "color": np.zeros((8, 8, 3)),
    ...      "mask": np.zeros((8, 8), np.uint16)}
    >>> pair_sheet([s], tile=16).shape
    (52, 72, 3)
    """
    rows: list[list[Any]] = []
    has_input = False
    for i, s in enumerate(samples):
        if i >= n:
            break
        get = {k.removesuffix(".png"): v for k, v in s.items()}
        has_input = has_input or get.get("input") is not None
        rows.append([np.asarray(get["sketch"]), get.get("input"), np.asarray(get["color"]),
                     label_image(np.asarray(get["mask"]))])
    titles = ["sketch", "model input", "colored", "mask"]
    if not has_input:
        rows = [[r[0], r[2], r[3]] for r in rows]
        titles = ["sketch", "colored", "mask"]
    else:
        rows = [[np.asarray(x) if x is not None else r[0] for x in r] for r in rows]
    return contact_sheet(rows, titles=titles, tile=tile)
