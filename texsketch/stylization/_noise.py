"""Procedural noise: 2-D simplex noise, fBm and sparse-convolution Gabor noise.

Both are built on :mod:`._hash` only (no library noise), so the OSL shader can
reproduce them: simplex noise bit-compatibly in float32 arithmetic, Gabor noise as
the same impulses summed per pixel.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import TypedDict

import cv2
import numpy as np
from numpy.typing import ArrayLike, NDArray

from ..errors import InputError
from ._hash import hash2, lowbias32, to_unit

__all__ = ["simplex2", "fbm", "gabor_geometry", "gabor_kernel", "gabor_noise", "multi_gabor"]

_F2 = np.float32(0.5 * (math.sqrt(3.0) - 1.0))
_G2 = np.float32((3.0 - math.sqrt(3.0)) / 6.0)
# eight unit gradient directions at multiples of 45°
_GRAD = np.array(
    [[math.cos(k * math.pi / 4), math.sin(k * math.pi / 4)] for k in range(8)], np.float32
)


def simplex2(x: ArrayLike, y: ArrayLike, seed: int = 0) -> NDArray[np.float32]:
    """2-D simplex noise (Perlin 2001, Gustavson's formulation) in about [-1, 1].

    N(x, y; ξ): smooth, zero at lattice vertices, gradients chosen by
    ``hash2(vertex, ξ) & 7`` among eight unit directions. The simplex noise 𝒩 that
    perturbs the primitives of §3.4.3 (Eqs. 12–13).

    Parameters
    ----------
    x, y : array_like
        Sample coordinates (broadcast together), float32 arithmetic.
    seed : int
        ξ, the noise seed.

    Returns
    -------
    ndarray of float32
        Noise values, shape of ``x`` and ``y`` broadcast.

    References
    ----------
    .. [1] TexSketch, §3.4.3 "Stochastic Primitives" (𝒩 of Eq. (12)).
    .. [2] S. Gustavson, "Simplex noise demystified", 2005.

    Examples
    --------
    >>> v = simplex2(np.linspace(0, 8, 200), 0.5, seed=1)
    >>> v.dtype.name, bool(np.abs(v).max() <= 1.0), float(simplex2(0.0, 0.0))
    ('float32', True, 0.0)
    """
    x = np.asarray(x, np.float32)
    y = np.asarray(y, np.float32)
    s = (x + y) * _F2
    i = np.floor(x + s)
    j = np.floor(y + s)
    t = (i + j) * _G2
    x0 = x - (i - t)
    y0 = y - (j - t)
    upper = x0 > y0
    i1 = upper.astype(np.float32)
    j1 = 1.0 - i1
    x1 = x0 - i1 + _G2
    y1 = y0 - j1 + _G2
    x2 = x0 - 1.0 + 2.0 * _G2
    y2 = y0 - 1.0 + 2.0 * _G2
    ii = i.astype(np.int64)
    jj = j.astype(np.int64)
    total = np.zeros(np.broadcast(x, y).shape, np.float32)
    for dx, dy, di, dj in ((x0, y0, 0, 0), (x1, y1, i1, j1), (x2, y2, 1, 1)):
        g = _GRAD[hash2(ii + np.asarray(di, np.int64), jj + np.asarray(dj, np.int64), seed) & 7]
        tt = np.float32(0.5) - dx * dx - dy * dy
        tt = np.maximum(tt, np.float32(0.0))
        tt2 = tt * tt
        total += tt2 * tt2 * (g[..., 0] * dx + g[..., 1] * dy)
    return np.float32(99.204) * total  # scales the extreme values to about ±1


def fbm(x: ArrayLike, y: ArrayLike, seed: int = 0, *, octaves: int = 3,
        lacunarity: float = 2.0, gain: float = 0.5) -> NDArray[np.float32]:
    """Fractal sum of simplex octaves, normalised to about [-1, 1].

    Σ_k gain^k · N(lacunarity^k · (x, y); seed + 7919·k) / Σ_k gain^k: the
    low-frequency noise of the watercolor wash and mask warp (§5), not a term of the
    paper's §3.4 equations.

    Parameters
    ----------
    x, y : array_like
        Sample coordinates (broadcast together).
    seed : int
        Seed of the first octave.
    octaves : int
        Number of simplex octaves summed.
    lacunarity : float
        Frequency ratio of successive octaves.
    gain : float
        Amplitude ratio of successive octaves.

    Returns
    -------
    ndarray of float32
        The normalised sum.

    Examples
    --------
    >>> v = fbm(np.linspace(0, 4, 50), 0.3, seed=2, octaves=2)
    >>> v.shape, bool(np.abs(v).max() <= 1.0)
    ((50,), True)
    """
    x = np.asarray(x, np.float32)
    y = np.asarray(y, np.float32)
    total = np.zeros(np.broadcast(x, y).shape, np.float32)
    amp, freq, norm = 1.0, 1.0, 0.0
    for k in range(int(octaves)):
        total += np.float32(amp) * simplex2(x * freq, y * freq, seed + 7919 * k)
        norm += amp
        amp *= gain
        freq *= lacunarity
    return total / np.float32(max(norm, 1e-6))


class GaborGeometry(TypedDict):
    """The derived constants of one Gabor component (:func:`gabor_geometry`)."""

    a: float
    cell: int
    r2max: int
    scale: float


# --- Gabor noise --------------------------------------------------------------------------
def _gabor_a(frequency: float, bandwidth: float) -> float:
    """Gaussian width a of a Gabor kernel with ``bandwidth`` relative to its frequency."""
    return bandwidth * frequency


def _gabor_radius(a: float) -> float:
    """Truncation radius: the Gaussian envelope falls below 5 % there."""
    return math.sqrt(-math.log(0.05) / math.pi) / a


def gabor_geometry(frequency: float, bandwidth: float,
                   impulses_per_cell: int) -> GaborGeometry:
    """The derived constants of one Gabor component, shared by both renderers.

    Parameters
    ----------
    frequency : float
        F = 1/λ in cycles per pixel.
    bandwidth : float
        Gaussian width relative to the frequency (a = bandwidth · F).
    impulses_per_cell : int
        Impulses per lattice cell.

    Returns
    -------
    dict
        ``a`` (Gaussian width), ``cell`` (lattice cell = ⌈radius⌉ px), ``r2max`` (⌊r²⌋:
        an integer offset d lies inside the kernel iff d·d ≤ r2max) and ``scale`` (three
        analytic standard deviations of G, by which it is divided).

    Examples
    --------
    >>> g = gabor_geometry(0.25, 0.8, 8)
    >>> round(g["a"], 3), g["cell"], g["r2max"], round(g["scale"], 4)
    (0.2, 5, 23, 4.2428)
    """
    a = _gabor_a(frequency, bandwidth)
    radius = _gabor_radius(a)
    cell = max(1, int(math.ceil(radius)))
    # Var G = (density) · E[w²] · ∫K² with ∫K² = (1 + exp(-2πF²/a²)) / (4a²)
    density = impulses_per_cell / cell**2
    std = math.sqrt(density * (1 + math.exp(-2 * math.pi * frequency**2 / a**2)) / (4 * a * a))
    return {"a": a, "cell": cell, "r2max": int(math.floor(radius * radius)), "scale": 3 * std}


def gabor_kernel(frequency: float, orientation: float,
                 bandwidth: float = 0.8) -> NDArray[np.float32]:
    """The truncated Gabor kernel K(x) = exp(-π a² |x|²) cos(2π F (x·ω)) on the pixel grid.

    ``a = bandwidth · F``, ``ω = (cos θ, sin θ)`` in (x, y) = (column, row) order;
    zero beyond the radius where the envelope drops below 5 %.

    Parameters
    ----------
    frequency : float
        F in cycles per pixel.
    orientation : float
        θ in radians.
    bandwidth : float
        Gaussian width relative to the frequency.

    Returns
    -------
    (2n + 1, 2n + 1) ndarray of float32
        The kernel, centred, n = ⌈radius⌉.

    References
    ----------
    .. [1] TexSketch, §3.4.5 "Structured Variance via Gabor Noise" (the kernel of G in
       Eq. (16)).
    .. [2] A. Lagae, S. Lefebvre, G. Drettakis, P. Dutré, "Procedural noise using
       sparse Gabor convolution", ACM TOG 28(3), 2009.

    Examples
    --------
    >>> k = gabor_kernel(0.25, 0.0)
    >>> k.shape, float(k[5, 5]), round(float(k[5, 7]), 3)
    ((11, 11), 1.0, -0.605)
    """
    a = _gabor_a(frequency, bandwidth)
    r = _gabor_radius(a)
    n = int(math.ceil(r))
    yy, xx = np.mgrid[-n : n + 1, -n : n + 1].astype(np.float32)
    env = np.exp(-math.pi * a * a * (xx * xx + yy * yy))
    along = xx * math.cos(orientation) + yy * math.sin(orientation)
    k = env * np.cos(2 * math.pi * frequency * along)
    k[xx * xx + yy * yy > r * r] = 0.0
    return k.astype(np.float32)


def _impulse_image(shape, cell: int, n_impulses: int, seed: int, pad: int) -> np.ndarray:
    """Sparse impulses at integer positions, ``n_impulses`` per lattice cell.

    Impulse k of cell (i, j) lies at ``cell·(i, j) + floor(cell · hash)`` with weight ±1
    (the hash's top bit).
    """
    h, w = shape
    hp, wp = h + 2 * pad, w + 2 * pad
    c0 = -((pad + cell - 1) // cell)
    ci = np.arange(c0, (w + pad) // cell + 1)
    cj = np.arange(c0, (h + pad) // cell + 1)
    # hash3(i, j, k, seed) = lowbias32(hash2(i, j, seed) ^ k): every impulse k of every
    # cell at once, the cell hash broadcast along the last axis
    hc = hash2(ci[None, :], cj[:, None], seed)[..., None]
    k3 = np.uint32(3) * np.arange(n_impulses, dtype=np.uint32)
    u = to_unit(lowbias32(hc ^ k3)) * np.float32(cell)
    px = (ci * cell + pad)[None, :, None] + np.floor(u).astype(np.int64)
    u = to_unit(lowbias32(hc ^ (k3 + np.uint32(1)))) * np.float32(cell)
    py = (cj * cell + pad)[:, None, None] + np.floor(u).astype(np.int64)
    wt = np.where(lowbias32(hc ^ (k3 + np.uint32(2))) >> np.uint32(31), 1.0, -1.0)
    ok = (px >= 0) & (px < wp) & (py >= 0) & (py < hp)
    # the weights are ±1, so the sums are small integers: exact in any order
    sums = np.bincount((py[ok] * wp + px[ok]), weights=wt[ok], minlength=hp * wp)
    return sums.astype(np.float32).reshape(hp, wp)


def gabor_noise(
    shape: tuple[int, int],
    *,
    frequency: float = 0.25,
    orientation: float | ArrayLike = 0.0,
    bandwidth: float = 0.8,
    impulses_per_cell: int = 8,
    seed: int = 0,
    n_orientations: int = 8,
) -> NDArray[np.float32]:
    """Sparse-convolution Gabor noise (Lagae et al. 2009), normalised to about [-1, 1].

    G(p) = Σ_i w_i K(p − x_i) over impulses x_i with random weights w_i = ±1, placed
    ``impulses_per_cell`` per lattice cell of the kernel's radius. The kernel sum is
    evaluated for every pixel at once as a convolution of the impulse image with K
    (the impulses lie on pixel centres, so this is exactly the per-pixel sum the OSL
    shader computes).

    Parameters
    ----------
    shape : tuple of int
        (H, W) of the noise image.
    frequency : float
        F in cycles per pixel (F = 1/λ for wavelength λ).
    orientation : float or (H, W) ndarray
        θ in radians. An array gives a per-pixel orientation (e.g. the direction
        field): the noise is evaluated for ``n_orientations`` orientations in [0, π)
        and interpolated linearly (K is π-periodic in θ).
    bandwidth : float
        Gaussian width relative to the frequency (a = bandwidth · F); smaller is more
        strongly oriented.
    impulses_per_cell : int
        Impulse density.
    seed : int
        Seed of the impulse hash.
    n_orientations : int
        Orientations evaluated (and interpolated) when ``orientation`` is an array.

    Returns
    -------
    (H, W) ndarray of float32
        Divided by three analytic standard deviations and clipped to [-1, 1].

    Raises
    ------
    InputError
        A non-positive frequency or bandwidth, no impulses, or an orientation field of
        another shape.

    References
    ----------
    .. [1] TexSketch, §3.4.5 "Structured Variance via Gabor Noise" (one term G of
       Eq. (16)).
    .. [2] A. Lagae, S. Lefebvre, G. Drettakis, P. Dutré, "Procedural noise using
       sparse Gabor convolution", ACM TOG 28(3), 2009.

    Examples
    --------
    >>> g = gabor_noise((32, 32), frequency=0.25, seed=3)
    >>> g.shape, g.dtype.name, bool(np.abs(g).max() <= 1), round(float(g.std()), 2)
    ((32, 32), 'float32', True, 0.32)
    """
    if frequency <= 0 or bandwidth <= 0 or impulses_per_cell < 1:
        raise InputError("gabor_noise: frequency and bandwidth must be > 0, impulses ≥ 1")
    h, w = shape
    geo = gabor_geometry(frequency, bandwidth, impulses_per_cell)
    cell = geo["cell"]
    pad = cell + 1
    impulses = _impulse_image((h, w), cell, impulses_per_cell, seed, pad)

    def conv(theta):
        k = gabor_kernel(frequency, float(theta), bandwidth)
        out = cv2.filter2D(impulses, cv2.CV_32F, k, borderType=cv2.BORDER_CONSTANT)
        return out[pad : pad + h, pad : pad + w]

    orient = np.asarray(orientation, np.float32)
    if orient.ndim == 0:
        g = conv(float(orient)) / np.float32(geo["scale"])
    else:
        if orient.shape != (h, w):
            raise InputError(f"orientation: shape {orient.shape} does not match {(h, w)}")
        n = int(n_orientations)
        pos = _mod_pi(orient)
        pos /= np.float32(np.pi / n)  # in [0, n]
        lo = np.minimum(np.floor(pos), np.float32(n - 1)).astype(np.int16)
        frac = pos
        frac -= lo  # pos - lo, in place (exact: lo is the integer part)
        del pos
        # each pixel reads the two orientations around its own: one orientation at a time
        # picks them out (no (n, H, W) stack), the same values as indexing a stack
        g0 = np.empty((h, w), np.float32)
        g1 = np.empty((h, w), np.float32)
        hi = lo + 1
        hi[hi == n] = 0
        for b in range(n):
            gb = conv(b * np.pi / n)
            np.copyto(g0, gb, where=lo == b)
            np.copyto(g1, gb, where=hi == b)
        del gb, lo, hi
        g = (1 - frac) * g0
        g1 *= frac
        g += g1
        g /= np.float32(geo["scale"])
    return np.clip(g, -1.0, 1.0, out=g)


def _mod_pi(x: np.ndarray) -> NDArray[np.float32]:
    """``np.mod(x, π)`` in float32, the same bytes ~3× faster: numpy's remainder is
    fmod (exact) plus the divisor where fmod's sign differs from it, and +0 for 0.
    """
    pi = np.float32(np.pi)
    m = np.fmod(np.asarray(x, np.float32), pi)
    m += np.float32(0.0)  # -0 -> +0 (x + 0 is x for every other x)
    np.add(m, pi, out=m, where=m < 0)
    return m


def multi_gabor(
    shape: tuple[int, int],
    *,
    frequencies: Sequence[float],
    weights: Sequence[float],
    orientations: Sequence[float],
    bandwidth: float = 0.8,
    impulses_per_cell: int = 8,
    seed: int = 0,
    direction: ArrayLike | None = None,
    follow: Sequence[float] | None = None,
    n_orientations: int = 8,
) -> NDArray[np.float32]:
    """Multi-frequency Gabor noise 𝒢(p) = Σ_k w_k G(p/λ_k, θ_k) (§3.4.5), in about [-1, 1].

    Component k is :func:`gabor_noise` at frequency F_k = 1/λ_k (evaluating G at p/λ_k
    is the unit-frequency kernel scaled by λ_k) and orientation θ_k, with its own seed
    ``seed + 104729·k``.

    Parameters
    ----------
    shape : tuple of int
        (H, W) of the noise image.
    frequencies : sequence of float
        F_k = 1/λ_k, cycles per pixel.
    weights : sequence of float
        w_k; components with w_k = 0 are skipped.
    orientations : sequence of float
        θ_k in radians.
    bandwidth : float
        Gaussian width relative to each frequency.
    impulses_per_cell : int
        Impulse density of every component.
    seed : int
        Seed of the first component.
    direction : (H, W) array_like, optional
        An angle field (radians): components that follow it are oriented by
        ``direction + θ_k``, so that grain follows the contours.
    follow : sequence of float, optional
        Per component, whether it follows ``direction`` (all of them when None).
    n_orientations : int
        Orientations interpolated for a following component.

    Returns
    -------
    (H, W) ndarray of float32
        Σ_k w_k G_k / Σ_k |w_k|.

    Raises
    ------
    InputError
        ``frequencies``, ``weights`` and ``orientations`` of different lengths.

    Notes
    -----
    Deviations from Eq. (16): the sum is divided by Σ|w_k| so 𝒢 stays in [-1, 1]
    whatever the weights (§3.4.6 then remaps it), and θ_k may be taken relative to the
    direction field (``follow``), which the paper's fixed θ_k do not do.

    References
    ----------
    .. [1] TexSketch, §3.4.5 "Structured Variance via Gabor Noise", Eq. (16).
    .. [2] A. Lagae, S. Lefebvre, G. Drettakis, P. Dutré, "Procedural noise using
       sparse Gabor convolution", ACM TOG 28(3), 2009.

    Examples
    --------
    >>> g = multi_gabor((32, 32), frequencies=(0.3, 0.1), weights=(0.7, 0.3),
    ...                 orientations=(0.0, 1.0), seed=1)
    >>> g.shape, bool(np.abs(g).max() <= 1), round(float(g.std()), 2)
    ((32, 32), True, 0.25)
    """
    freqs, wts, thetas = list(frequencies), list(weights), list(orientations)
    if not (len(freqs) == len(wts) == len(thetas)):
        raise InputError("gabor: frequencies, weights and orientations need the same length")
    total = np.zeros(shape, np.float32)
    norm = sum(abs(x) for x in wts) or 1.0
    for k, (f, wk, th) in enumerate(zip(freqs, wts, thetas, strict=True)):
        if wk == 0:
            continue
        along = direction is not None and (follow is None or bool(follow[k]))
        theta = np.asarray(direction, np.float32) + np.float32(th) if along else th
        total += np.float32(wk) * gabor_noise(
            shape, frequency=f, orientation=theta, bandwidth=bandwidth,
            impulses_per_cell=impulses_per_cell, seed=seed + 104729 * k,
            n_orientations=n_orientations,
        )
    return total / np.float32(norm)
