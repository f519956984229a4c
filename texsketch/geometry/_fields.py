"""The `Fields` type: dense geometric descriptor fields of §3.3."""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import NDArray

from .._checks import read_only

__all__ = ["Fields"]


@dataclass(frozen=True)
class Fields:
    """Descriptor fields for a whole image, computed per region (§3.3).

    Returned by :func:`~texsketch.geometry.describe`; its arrays are read-only. All
    maps are ``(H, W) float32``; outside every region they are 0 (``nearest`` is -1).

    Parameters
    ----------
    dist : (H, W) ndarray of float32
        M_dist in [0, 1] (§3.3.1): M_interior inside regions, M_global elsewhere.
    dist_global : (H, W) ndarray of float32
        M_global = (d / d_max)^γ in [0, 1] (Eq. 3).
    dist_interior : (H, W) ndarray of float32
        M_interior = (d / L_nearest(p))^γ in [0, 1] (Eq. 4).
    distance : (H, W) ndarray of float32
        d(p) in pixels, Euclidean distance to the nearest boundary pixel of the region
        (Eq. 2).
    curv : (H, W) ndarray of float32
        M_curv in [0, 1] (§3.3.2): 0 straight, 1 sharp corner, propagated with exp(-d/σ).
    shadow : (H, W) ndarray of float32
        M_shadow in [0, 1] (§3.3.3, Eq. 8).
    dir : (H, W) ndarray of float32
        Direction-field angle φ in radians, (-π, π] (§3.3.4).
    nearest : (H, W, 2) ndarray of int32
        (y, x) of the nearest boundary pixel e_p, -1 outside regions.
    light_angle : float
        The light orientation α used for the shadow proxy.
    params : dict of str to object
        Every parameter used (σ, γ, R, ...), for provenance; not compared by ``==``.

    See Also
    --------
    texsketch.geometry.describe : Computes them.
    """

    dist: np.ndarray
    dist_global: np.ndarray
    dist_interior: np.ndarray
    distance: np.ndarray
    curv: np.ndarray
    shadow: np.ndarray
    dir: np.ndarray
    nearest: np.ndarray
    light_angle: float
    params: dict[str, Any] = field(default_factory=dict, compare=False)

    def __post_init__(self) -> None:
        read_only([self.dist, self.dist_global, self.dist_interior, self.distance, self.curv,
                   self.shadow, self.dir, self.nearest])

    @property
    def shape(self) -> tuple[int, int]:
        """``(H, W)`` of every map."""
        h, w = self.dist.shape
        return h, w

    @property
    def dir_unit(self) -> np.ndarray:
        """``a(p) = M_dir / 255`` as a float in [0, 1] (the shader's direction input)."""
        return ((self.dir + math.pi) / (2 * math.pi)).astype(np.float32)

    def to_uint8(self) -> dict[str, NDArray[np.uint8]]:
        """The paper's 8-bit encodings of every field.

        Returns
        -------
        dict of str to (H, W) ndarray of uint8
            ``dist_global``, ``dist_interior``, ``dist``, ``curv``, ``shadow``:
            ``round(v · 255)``; ``dir``: ``M_dir = round((φ + π) / 2π · 255)``
            (§3.3.4, Eq. 9).

        References
        ----------
        .. [1] TexSketch, §3.3.1 "Distance to Edge" ("two normalized 8-bit
           representations") and §3.3.4 "Direction Field", Eq. (9).

        Examples
        --------
        >>> from texsketch.geometry import describe
        >>> lab = np.zeros((16, 16), np.int32); lab[2:14, 2:14] = 1
        >>> u8 = describe(lab, light_angle=0.0).to_uint8()
        >>> sorted(u8), u8["dir"].dtype.name, int(u8["dist"][0, 0])
        (['curv', 'dir', 'dist', 'dist_global', 'dist_interior', 'shadow'], 'uint8', 0)
        """

        def q(v: np.ndarray) -> NDArray[np.uint8]:
            return np.clip(np.rint(v * 255.0), 0, 255).astype(np.uint8)

        return {
            "dist_global": q(self.dist_global),
            "dist_interior": q(self.dist_interior),
            "dist": q(self.dist),
            "curv": q(self.curv),
            "shadow": q(self.shadow),
            "dir": q((self.dir + math.pi) / (2 * math.pi)),
        }
