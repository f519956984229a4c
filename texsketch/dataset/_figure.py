"""A picture of every sketch augmentation: what it does and on which side of the pair.

``python -m texsketch.dataset._figure docs/img/augmentations.png`` regenerates the figure
of ``docs/generate.md``.
"""

from __future__ import annotations

import sys
from typing import Any

import numpy as np
from numpy.typing import NDArray
from PIL import Image

from .. import samples
from ..io import load_sketch
from ..pipeline import colorize
from ..viz import panel_grid
from ._augment import affine, dropout, gaps, jpeg, line_width, paper_noise, scan_blur, wobble

__all__ = ["augmentation_panels", "augmentation_figure", "SHOWN"]

#: The amounts the figure shows each augmentation at (the top of a useful range).
SHOWN: dict[str, Any] = {
    "line_width": 2.5, "thin": -1.0, "wobble": 3.0, "rotate": 12.0, "scale": 1.1, "shear": 0.15,
    "dropout": 0.3, "gaps": 12, "noise": 0.08, "blur": 1.5, "jpeg": 15}


def augmentation_panels(sketch: NDArray[np.float32], *, seed: int = 0, style: str = "base",
                        colorize_options: dict[str, Any] | None = None
                        ) -> list[tuple[str, NDArray[Any]]]:
    """Captioned panels: each aligned augmentation with its colored output, then each
    model-input augmentation.

    Parameters
    ----------
    sketch : (H, W) ndarray of float32
        A sketch, 1 = paper.
    seed : int
        Seed of the random augmentations and of the colorization.
    style : str
        The style the aligned rows are colorized in.
    colorize_options : dict, optional
        Passed to :func:`texsketch.colorize`.

    Returns
    -------
    list of (str, ndarray)
        ``(caption, image)`` in reading order: the sketch, the aligned augmentations
        (sketch, then its colorization: the pair stays aligned), the model-input ones.

    Examples
    --------
    >>> box = np.ones((48, 48), np.float32); box[8:40, 8] = box[8:40, 39] = 0.0
    >>> box[8, 8:40] = box[39, 8:40] = 0.0
    >>> panels = augmentation_panels(box)
    >>> len(panels), panels[0][0], panels[-1][0]
    (18, 'aligned: original', 'input only: all five')
    """
    rng = lambda k: np.random.default_rng([seed, k])  # noqa: E731 - one stream per panel
    kw = dict(colorize_options or {})
    s = SHOWN
    aligned = [
        ("original", sketch),
        (f"line width +{s['line_width']:g} px", line_width(sketch, s["line_width"])),
        (f"line width {s['thin']:g} px", line_width(sketch, s["thin"])),
        (f"wobble {s['wobble']:g} px", wobble(sketch, s["wobble"], rng(1))),
        (f"rotate {s['rotate']:g} deg", affine(sketch, s["rotate"], 1.0, 0.0)),
        (f"scale {s['scale']:g}, shear {s['shear']:g}",
         affine(sketch, 0.0, s["scale"], s["shear"])),
    ]
    panels: list[tuple[str, NDArray[Any]]] = []
    for title, img in aligned:
        res = colorize(img, style=style, seed=seed, **kw)
        panels += [(f"aligned: {title}", img), (f"-> colored ({style})", res.image)]
    model_input = [
        (f"stroke dropout p={s['dropout']:g}", dropout(sketch, s["dropout"], rng(2))),
        (f"{s['gaps']} gaps", gaps(sketch, s["gaps"], rng(3))),
        (f"scan blur sigma {s['blur']:g} px", scan_blur(sketch, s["blur"])),
        (f"paper noise std {s['noise']:g}", paper_noise(sketch, s["noise"], rng(4))),
        (f"JPEG quality {s['jpeg']}", jpeg(sketch, s["jpeg"])),
        ("all five", jpeg(paper_noise(scan_blur(gaps(dropout(
            sketch, s["dropout"], rng(2)), s["gaps"], rng(3)), s["blur"]), s["noise"],
            rng(4)), s["jpeg"])),
    ]
    panels += [(f"input only: {t}", img) for t, img in model_input]
    return panels


def augmentation_figure(sketch: NDArray[np.float32], *, seed: int = 0, style: str = "base",
                        tile: int = 200) -> NDArray[np.uint8]:
    """:func:`augmentation_panels` laid out in a grid of four columns.

    Parameters
    ----------
    sketch : (H, W) ndarray of float32
        A sketch, 1 = paper.
    seed : int
        Seed of the augmentations and the colorization.
    style : str
        The style of the aligned pairs.
    tile : int
        Tile size, px.

    Returns
    -------
    (H, W, 3) ndarray of uint8
        The figure.

    Examples
    --------
    >>> box = np.ones((48, 48), np.float32); box[8:40, 8] = box[8:40, 39] = 0.0
    >>> box[8, 8:40] = box[39, 8:40] = 0.0
    >>> augmentation_figure(box, tile=64).shape     # 5 rows of 4 captioned tiles
    (466, 286, 3)
    """
    return panel_grid(augmentation_panels(sketch, seed=seed, style=style), ncol=4, tile=tile,
                      caption=22)


if __name__ == "__main__":  # pragma: no cover - the docs figure
    img = augmentation_figure(load_sketch(samples.load("house"), max_side=256))
    Image.fromarray(img).save(sys.argv[1] if len(sys.argv) > 1 else "augmentations.png")
