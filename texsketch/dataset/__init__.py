"""Paired dataset generation at scale (``texsketch generate``), on Dask.

Every input sketch × style × variant becomes a colored sketch with its flat colours, the
input's region label map and a manifest row holding every parameter. Each output's
randomness comes from ``derive_seed(seed, input key, style, variant)``, so the bytes do
not depend on the worker count or the order work is done; a run killed at any moment
resumes where it was. See ``docs/generate.md``.

Needs the ``dist`` extra (dask[distributed], dask-jobqueue, pyarrow, webdataset).
"""

from . import decoders
from ._augment import augment_sketch, degrade_input
from ._cluster import CLUSTERS, make_cluster, open_client
from ._figure import augmentation_figure, augmentation_panels
from ._generate import FORMATS, Summary, generate
from ._inputs import (
    LAYOUTS,
    QUICKDRAW_SIZE,
    QUICKDRAW_WIDTH,
    Input,
    discover,
    load_input,
    rasterize_strokes,
    read_class_map,
)
from ._jitter import JITTER, jitter_style, jitter_table
from ._manifest import TIMING_COLUMNS, style_from_row
from ._read import label_image, pair_sheet, read_hf, read_webdataset
from ._samples import fit_sketch, split_of
from ._settings import ALIGNED_AUGMENTS, FITS, INPUT_AUGMENTS, DatasetSettings, parse_splits

__all__ = [
    "generate",
    "style_from_row",
    "Summary",
    "discover",
    "Input",
    "load_input",
    "rasterize_strokes",
    "QUICKDRAW_SIZE",
    "QUICKDRAW_WIDTH",
    "read_class_map",
    "jitter_style",
    "jitter_table",
    "JITTER",
    "make_cluster",
    "open_client",
    "LAYOUTS",
    "FORMATS",
    "CLUSTERS",
    "TIMING_COLUMNS",
    "DatasetSettings",
    "FITS",
    "ALIGNED_AUGMENTS",
    "INPUT_AUGMENTS",
    "parse_splits",
    "fit_sketch",
    "split_of",
    "augment_sketch",
    "degrade_input",
    "augmentation_panels",
    "augmentation_figure",
    "decoders",
    "read_webdataset",
    "read_hf",
    "label_image",
    "pair_sheet",
]
