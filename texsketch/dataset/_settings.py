"""Frozen, validated settings of a generated dataset's samples: size, splits, augmentations.

Declared once here (:func:`texsketch._checks.setting`): :func:`texsketch.dataset.generate`
takes them by name (``fit="pad"``, ``splits="train=0.9,val=0.1"``, ``aug_wobble=2``) or
as one :class:`DatasetSettings`; ``texsketch generate``'s flags and their ``--help``
are built from the fields, and ``docs/settings.md`` lists them.

Every augmentation defaults to 0 (off): a run without them writes the same bytes as
before they existed.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from .._checks import Settings, setting
from ..errors import InputError
from ..styles import FAMILIES_ANY, preset_names

__all__ = ["DatasetSettings", "FITS", "MASK_BITS", "ALIGNED_AUGMENTS", "INPUT_AUGMENTS",
           "parse_splits"]

#: How ``size`` is met: the long side (aspect kept, today's default), or an N×N square.
FITS = ("long", "pad", "crop", "resize")

#: Augmentations applied to the sketch *before* colorization: the colored output is
#: computed from the augmented sketch, so the pair stays aligned.
ALIGNED_AUGMENTS = ("aug_line_width", "aug_wobble", "aug_rotate", "aug_scale", "aug_shear")
#: Augmentations applied to the model-input side only (``inputs/ID_vK.png``); the
#: target (colored output, mask) is the clean sketch's.
INPUT_AUGMENTS = ("aug_dropout", "aug_gaps", "aug_noise", "aug_blur", "aug_jpeg")

#: ``mask_bits`` choices: always 16-bit label maps, or 8-bit when the labels fit.
MASK_BITS = ("16", "auto")

#: Settings of how a run goes, not of what it writes: outside the fingerprint.
RUN_ONLY = ("license", "shuffle_buffer", "cluster_timeout", "prune", "verify")

#: Longest split name, characters.
_MAX_NAME = 32


def parse_splits(text: str) -> tuple[tuple[str, float], ...]:
    """``"train=0.9,val=0.05,test=0.05"`` → ``(("train", 0.9), ...)``, checked.

    Parameters
    ----------
    text : str
        Comma-separated ``name=fraction``; fractions are positive and sum to 1
        (within 1e-6). ``"none"`` or ``""`` = no splits.

    Returns
    -------
    tuple of (str, float)
        The splits in the order given.

    Raises
    ------
    InputError
        A malformed entry, a repeated or bad name, or fractions that do not sum to 1.

    Examples
    --------
    >>> parse_splits("train=0.9,val=0.05,test=0.05")
    (('train', 0.9), ('val', 0.05), ('test', 0.05))
    >>> parse_splits("train=0.9,val=0.2")
    Traceback (most recent call last):
    ...
    texsketch.errors.InputError: splits: fractions sum to 1.1, expected 1 ('train=0.9,val=0.2')
    """
    if not text.strip() or text.strip() == "none":
        return ()
    out: list[tuple[str, float]] = []
    for item in text.split(","):
        name, eq, frac = item.strip().partition("=")
        name = name.strip()
        if not eq or not name:
            raise InputError(f"splits: expected name=fraction, got {item.strip()!r} ({text!r})")
        if (len(name) > _MAX_NAME or not name.replace("_", "").isalnum()
                or not name[0].isalpha()):
            raise InputError(f"splits: {name!r} is not a split name (letters, digits, _; "
                             f"starting with a letter)")
        if name in dict(out):
            raise InputError(f"splits: {name!r} is given twice")
        try:
            f = float(frac)
        except ValueError:
            raise InputError(f"splits: {name}: expected a fraction, got {frac.strip()!r}") \
                from None
        if not math.isfinite(f) or not 0.0 < f <= 1.0:
            raise InputError(f"splits: {name}: the fraction must be in (0, 1], got {frac.strip()}")
        out.append((name, f))
    total = math.fsum(f for _, f in out)
    if abs(total - 1.0) > 1e-6:
        raise InputError(f"splits: fractions sum to {total:g}, expected 1 ({text!r})")
    return tuple(out)


@dataclass(frozen=True)
class DatasetSettings(Settings):
    """How every sample of :func:`texsketch.dataset.generate` is shaped, split and augmented.

    ``fit`` acts on the sketch before anything else, so every output of a sample (the
    colored and flat images, the label map, the fields) is computed at the fitted size:
    nothing is resampled after colorization, the label map holds exact labels. The
    ``aug_line_width`` … ``aug_shear`` augmentations (:data:`ALIGNED_AUGMENTS`) change
    the sketch before colorization (the pair stays aligned); ``aug_dropout`` …
    ``aug_jpeg`` (:data:`INPUT_AUGMENTS`) make a degraded model input beside the clean
    sketch. Each sample's draws come from ``derive_seed(seed, input key, "augment",
    variant)`` and are recorded in the manifest (``augment``, JSON).
    """

    where = "generate"

    fit: str = setting("long", choices=FITS,
                       doc="how size is met: 'long' = long side N, aspect kept; 'pad' = "
                       "N×N, centred on paper white; 'crop' = short side N, centre crop; "
                       "'resize' = N×N, stretched")
    splits: str = setting("none", doc="name=fraction,... (e.g. train=0.9,val=0.05,"
                          "test=0.05), assigned by a stable hash of the input key; none = "
                          "no splits")
    license: str = setting("unknown", doc="licence of the dataset, for the Hugging Face "
                           "card (an SPDX id such as cc-by-4.0, or 'other')")
    shuffle_buffer: int = setting(0, 0, 1_000_000, "shard shuffle buffer, rows: shards "
                                  "(webdataset, hf) take rows through a seeded buffer of "
                                  "this size, so one sketch's variants are spread; 0 = in "
                                  "manifest order")
    mask_bits: str = setting("16", choices=MASK_BITS, doc="label maps as 16-bit PNGs, or "
                             "'auto': 8-bit where every label is < 256 (what every image "
                             "decoder reads exactly); the manifest's mask_bits says which")
    aug_line_width: float = setting(0.0, 0.0, 8.0, "line width change drawn in ±a px "
                                    "(thicken > 0, thin < 0); aligned")
    aug_wobble: float = setting(0.0, 0.0, 16.0, "stroke wobble: largest displacement of a "
                                "smooth random warp, px; aligned")
    aug_rotate: float = setting(0.0, 0.0, 45.0, "rotation drawn in ±a degrees; aligned")
    aug_scale: float = setting(0.0, 0.0, 0.5, "scale drawn in 1 ± a; aligned")
    aug_shear: float = setting(0.0, 0.0, 0.5, "shear drawn in ±a; aligned")
    aug_dropout: float = setting(0.0, 0.0, 1.0, "probability that a stroke piece is "
                                 "dropped; model input only")
    aug_gaps: int = setting(0, 0, 1000, "at most this many small gaps cut into the lines; "
                            "model input only")
    aug_noise: float = setting(0.0, 0.0, 0.5, "paper noise: largest std of a grainy "
                               "intensity noise; model input only")
    aug_blur: float = setting(0.0, 0.0, 8.0, "scan blur: largest Gaussian σ, px; model "
                              "input only")
    aug_jpeg: int = setting(0, 0, 95, "JPEG re-encoding at a quality drawn in [a, 95]; "
                            "0 = off; model input only")
    style_sampler: str = setting("none", doc="families (comma-separated presets, or 'any') "
                                 "to draw new styles from for every input "
                                 "(texsketch.styles.sample_style) instead of the styles "
                                 "given; none = the styles as given")
    styles_per_input: int = setting(1, 1, 1000, "styles drawn per input with style_sampler "
                                    "(style k from family k mod the number of families)")
    cluster_timeout: float = setting(1800.0, 0.0, 7 * 86400.0, "how long to wait for the first "
                                     "worker of --scheduler or --cluster (0 = forever) before "
                                     "stopping in one line", units="s")
    prune: bool = setting(False, doc="remove the files of an earlier run that this run's "
                          "manifest does not list (e.g. after a smaller --limit); without "
                          "it they are counted and reported")
    verify: bool = setting(False, doc="on a resume, re-hash every file of a finished input "
                           "(sha256, as recorded); without it a finished input is trusted "
                           "when its part matches and every file has its recorded size")

    def __post_init__(self) -> None:
        super().__post_init__()
        if not isinstance(self.splits, str):
            raise InputError(f"splits: expected text such as 'train=0.9,val=0.1', "
                             f"got {self.splits!r}")
        if not isinstance(self.license, str) or not self.license.strip() or any(
                c.isspace() for c in self.license):
            raise InputError(f"license: expected one word (an SPDX id), got {self.license!r}")
        parse_splits(self.splits)
        _ = self.sampler_families  # validates the families

    @property
    def sampler_families(self) -> tuple[str, ...]:
        """The families of ``style_sampler`` (``()`` when off)."""
        if not isinstance(self.style_sampler, str):
            raise InputError(f"style_sampler: expected text such as 'pencil,cel' or 'any', "
                             f"got {self.style_sampler!r}")
        if self.style_sampler.strip() == "none":
            return ()
        fams = tuple(f.strip() for f in self.style_sampler.split(",") if f.strip())
        valid = set(preset_names()) | {FAMILIES_ANY}
        bad = [f for f in fams if f not in valid]
        if not fams or bad:
            raise InputError(f"style_sampler: unknown family {(bad or [''])[0]!r}; valid: "
                             f"{', '.join(sorted(valid))} or none")
        return fams

    @property
    def split_table(self) -> tuple[tuple[str, float], ...]:
        """The splits as ``((name, fraction), ...)``; empty without splits."""
        return parse_splits(self.splits)

    @property
    def aligned(self) -> bool:
        """Whether any augmentation changes the sketch before colorization."""
        return any(getattr(self, n) for n in ALIGNED_AUGMENTS)

    @property
    def degraded(self) -> bool:
        """Whether a degraded model input is made (any model-input augmentation)."""
        return any(getattr(self, n) for n in INPUT_AUGMENTS)

    @property
    def changed(self) -> dict[str, object]:
        """The settings that differ from the defaults (what a run's fingerprint holds)."""
        default = DatasetSettings()
        return {k: v for k, v in self.params.items() if getattr(default, k) != v
                and k not in RUN_ONLY}
