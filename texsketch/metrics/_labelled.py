"""The labelled semantic set: drawings whose regions a person labelled (#21 item 6).

``texsketch/data/labelled/labels.toml`` lists the twelve bundled samples and 36 more
line drawings (``*.png`` in the same folder; 16 categories' worth of animals, faces,
vehicles, buildings, plants, food and made objects). Every region is labelled by a point
inside it with its role and the colour families a person accepts for it, written from
common knowledge independently of the semantic planner's knowledge base (the source is
``texsketch/metrics/_make_labelled.py``). :func:`semantic_plausibility` scores a plan or
an image against :meth:`LabelledSketch.labels`.
"""

from __future__ import annotations

import tomllib
from dataclasses import dataclass
from functools import lru_cache
from pathlib import Path

import numpy as np
from numpy.typing import NDArray

from .. import samples
from ..errors import InputError
from ..io import load_sketch
from ._common import RegionsLike
from ._semantic import FAMILY_NAMES

__all__ = ["LabelledRegion", "LabelledSketch", "labelled_set", "LABELLED_DIR"]

#: The folder of the shipped set.
LABELLED_DIR = Path(__file__).resolve().parents[1] / "data" / "labelled"


@dataclass(frozen=True)
class LabelledRegion:
    """One hand label.

    Parameters
    ----------
    at : (int, int)
        ``(x, y)``, a pixel inside the region.
    role : str
        What the region is (``"ear"``, ``"window pane"``).
    families : frozenset of str
        The acceptable colour families (names of ``COLOR_FAMILIES``).
    """

    at: tuple[int, int]
    role: str
    families: frozenset[str]


@dataclass(frozen=True)
class LabelledSketch:
    """A drawing of the labelled set.

    Parameters
    ----------
    name : str
        The drawing's name.
    category : str
        What it shows (the planner's category hint).
    about : str
        A one-line description.
    source : str
        ``"sample:NAME"`` (a bundled sample) or the path of its PNG.
    regions : tuple of LabelledRegion
        The hand labels, one per region.
    """

    name: str
    category: str
    about: str
    source: str
    regions: tuple[LabelledRegion, ...]

    def image(self) -> NDArray[np.float32]:
        """The drawing as ``load_sketch`` gives it.

        Returns
        -------
        (H, W) ndarray of float32
            1 = paper white.

        Examples
        --------
        >>> labelled_set()[0].image().shape
        (512, 512)
        """
        if self.source.startswith("sample:"):
            return samples.load(self.source.removeprefix("sample:"))
        return load_sketch(self.source)

    def labels(self, regions: RegionsLike) -> dict[int, set[str]]:
        """Acceptable families per region id of a segmentation of :meth:`image`.

        Each label's point names the region that holds it; a point on a line takes the
        most common region within 3 px. Two labels in one region (a segmentation that
        merged two parts) accept the families both accept, or else either's.

        Parameters
        ----------
        regions : Regions or (H, W) array_like of int
            The partition of this drawing (0 = no region).

        Returns
        -------
        dict
            ``{region_id: set of family names}``, the labels ``semantic_plausibility``
            takes.

        Raises
        ------
        InputError
            A label map of another shape than the drawing's labels assume.

        Examples
        --------
        >>> from texsketch.segmentation import segment
        >>> cat = next(s for s in labelled_set() if s.name == "cat_face")
        >>> sorted(cat.labels(segment(cat.image()))[5])
        ['black', 'brown', 'cream', 'grey', 'orange', 'white']
        """
        lab = np.asarray(getattr(regions, "labels", regions))
        if lab.ndim != 2:
            raise InputError(f"regions: expected a 2-D label map, got shape {lab.shape}")
        out: dict[int, set[str]] = {}
        for r in self.regions:
            x, y = r.at
            if not (0 <= y < lab.shape[0] and 0 <= x < lab.shape[1]):
                raise InputError(f"{self.name}: label point {r.at} lies outside the "
                                 f"{lab.shape[1]}x{lab.shape[0]} label map")
            rid = int(lab[y, x])
            if rid == 0:
                win = lab[max(y - 3, 0):y + 4, max(x - 3, 0):x + 4]
                ids, counts = np.unique(win[win > 0], return_counts=True)
                if not ids.size:
                    continue
                rid = int(ids[np.argmax(counts)])
            if rid in out:
                both = out[rid] & r.families
                out[rid] = both or (out[rid] | r.families)
            else:
                out[rid] = set(r.families)
        return out


def _read(path: Path) -> tuple[LabelledSketch, ...]:
    try:
        data = tomllib.loads(path.read_text(encoding="utf-8"))
    except (OSError, tomllib.TOMLDecodeError) as e:
        raise InputError(f"labels: cannot read {path}: {e}") from None
    out = []
    for k, entry in enumerate(data.get("sketch", [])):
        try:
            name = str(entry["name"])
            if "sample" in entry:
                source = f"sample:{entry['sample']}"
            else:
                source = str(path.parent / entry["image"])
            regs = []
            for reg in entry["regions"]:
                fams = frozenset(reg["families"])
                bad = fams - set(FAMILY_NAMES)
                if bad:
                    raise ValueError(f"unknown colour family {sorted(bad)[0]!r} in "
                                     f"{name!r}")
                x, y = (int(v) for v in reg["at"])
                regs.append(LabelledRegion((x, y), str(reg["role"]), fams))
            out.append(LabelledSketch(name, str(entry["category"]), str(entry["about"]),
                                      source, tuple(regs)))
        except (KeyError, TypeError, ValueError) as e:
            raise InputError(f"labels: {path} sketch {k}: missing or bad field: {e}") from None
    return tuple(out)


@lru_cache(maxsize=4)
def _cached(path: str) -> tuple[LabelledSketch, ...]:
    return _read(Path(path))


def labelled_set(path: str | Path | None = None) -> list[LabelledSketch]:
    """The labelled semantic set (the shipped one, or a ``labels.toml`` of your own).

    Parameters
    ----------
    path : str or path-like, optional
        A labels file in the shipped schema (its header documents it); images are
        relative to its folder. Default: ``LABELLED_DIR / "labels.toml"``.

    Returns
    -------
    list of LabelledSketch
        The bundled samples first, then the drawings.

    Raises
    ------
    InputError
        An unreadable file, a missing field or an unknown colour family.

    Examples
    --------
    >>> items = labelled_set()
    >>> len(items), len({s.category for s in items}) >= 15
    (48, True)
    >>> items[0].name, items[0].regions[0].role
    ('house', 'sun')
    """
    p = Path(path) if path is not None else LABELLED_DIR / "labels.toml"
    return list(_cached(str(p.resolve())))
