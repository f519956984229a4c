"""Procedural noise: 2-D simplex noise, fBm and sparse-convolution Gabor noise.

Both are built on :mod:`._hash` only (no library noise), so the OSL shader can
reproduce them: simplex noise bit-compatibly in float32 arithmetic, Gabor noise as
the same impulses summed per pixel.
"""

from __future__ import annotations

import math

import numpy as np

from ._hash import hash2, lowbias32, to_unit

__all__ = ["simplex2", "fbm", "gabor_geometry", "gabor_kernel", "gabor_noise", "multi_gabor"]

_F2 = np.float32(0.5 * (math.sqrt(3.0) - 1.0))
_G2 = np.float32((3.0 - math.sqrt(3.0)) / 6.0)
# eight unit gradient directions at multiples of 45°
_GRAD = np.array(
    [[math.cos(k * math.pi / 4), math.sin(k * math.pi / 4)] for k in range(8)], np.float32
)


def simplex2(x, y, seed=0) -> np.ndarray:
    """2-D simplex noise (Perlin 2001, Gustavson's formulation) in about [-1, 1].

    N(x, y; ξ): smooth, zero at lattice vertices, gradients chosen by
    ``hash2(vertex, ξ) & 7`` among eight unit directions.

    Parameters
    ----------
    x, y : array_like
        Sample coordinates (broadcast together), float32 arithmetic.
    seed : int
        ξ, the noise seed.

    Returns
    -------
    ndarray of float32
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


def fbm(x, y, seed=0, *, octaves=3, lacunarity=2.0, gain=0.5) -> np.ndarray:
    """Fractal sum of simplex octaves, normalised to about [-1, 1]."""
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


# --- Gabor noise --------------------------------------------------------------------------
def _gabor_a(frequency: float, bandwidth: float) -> float:
    """Gaussian width a of a Gabor kernel with ``bandwidth`` relative to its frequency."""
    return bandwidth * frequency


def _gabor_radius(a: float) -> float:
    """Truncation radius: the Gaussian envelope falls below 5 % there."""
    return math.sqrt(-math.log(0.05) / math.pi) / a


def gabor_geometry(frequency: float, bandwidth: float, impulses_per_cell: int) -> dict:
    """The derived constants of one Gabor component, shared by both renderers.

    ``a`` (Gaussian width), ``cell`` (lattice cell = ⌈radius⌉ px), ``r2max`` (⌊r²⌋: an
    integer offset d lies inside the kernel iff d·d ≤ r2max) and ``scale`` (three
    analytic standard deviations of G, by which it is divided).
    """
    a = _gabor_a(frequency, bandwidth)
    radius = _gabor_radius(a)
    cell = max(1, int(math.ceil(radius)))
    # Var G = (density) · E[w²] · ∫K² with ∫K² = (1 + exp(-2πF²/a²)) / (4a²)
    density = impulses_per_cell / cell**2
    std = math.sqrt(density * (1 + math.exp(-2 * math.pi * frequency**2 / a**2)) / (4 * a * a))
    return {"a": a, "cell": cell, "r2max": int(math.floor(radius * radius)), "scale": 3 * std}


def gabor_kernel(frequency: float, orientation: float, bandwidth: float = 0.8) -> np.ndarray:
    """The truncated Gabor kernel K(x) = exp(-π a² |x|²) cos(2π F (x·ω)) on the pixel grid.

    ``a = bandwidth · F``, ``ω = (cos θ, sin θ)`` in (x, y) = (column, row) order;
    zero beyond the radius where the envelope drops below 5 %.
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
    """Sparse impulses: each lattice cell holds ``n_impulses`` at integer positions
    ``cell·(i, j) + floor(cell · hash)`` with weights ±1 (the hash's top bit)."""
    h, w = shape
    c0 = -((pad + cell - 1) // cell)
    ci = np.arange(c0, (w + pad) // cell + 1)
    cj = np.arange(c0, (h + pad) // cell + 1)
    I, J = np.meshgrid(ci, cj)
    img = np.zeros((h + 2 * pad, w + 2 * pad), np.float32)
    hc = hash2(I, J, seed)  # hash3(i, j, k, seed) = lowbias32(hash2(i, j, seed) ^ k)
    for k in range(n_impulses):
        hx = lowbias32(hc ^ np.uint32(3 * k))
        hy = lowbias32(hc ^ np.uint32(3 * k + 1))
        hw = lowbias32(hc ^ np.uint32(3 * k + 2))
        px = I * cell + np.floor(to_unit(hx) * cell).astype(np.int64) + pad
        py = J * cell + np.floor(to_unit(hy) * cell).astype(np.int64) + pad
        wt = np.where(hw >> np.uint32(31), np.float32(1.0), np.float32(-1.0))
        ok = (px >= 0) & (px < w + 2 * pad) & (py >= 0) & (py < h + 2 * pad)
        np.add.at(img, (py[ok], px[ok]), wt[ok])
    return img


def gabor_noise(
    shape,
    *,
    frequency: float = 0.25,
    orientation=0.0,
    bandwidth: float = 0.8,
    impulses_per_cell: int = 8,
    seed: int = 0,
    n_orientations: int = 8,
) -> np.ndarray:
    """Sparse-convolution Gabor noise (Lagae et al. 2009), normalised to about [-1, 1].

    G(p) = Σ_i w_i K(p − x_i) over impulses x_i with random weights w_i = ±1, placed
    ``impulses_per_cell`` per lattice cell of the kernel's radius. The kernel sum is
    evaluated for every pixel at once as a convolution of the impulse image with K
    (the impulses lie on pixel centres, so this is exactly the per-pixel sum the OSL
    shader computes).

    Parameters
    ----------
    shape : (H, W)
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

    Returns
    -------
    (H, W) ndarray of float32
        Divided by three analytic standard deviations and clipped to [-1, 1].
    """
    import cv2

    if frequency <= 0 or bandwidth <= 0 or impulses_per_cell < 1:
        from ..errors import InputError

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
        g = conv(float(orient))
    else:
        if orient.shape != (h, w):
            from ..errors import InputError

            raise InputError(f"orientation: shape {orient.shape} does not match {(h, w)}")
        n = int(n_orientations)
        pos = np.mod(orient, np.float32(np.pi)) / np.float32(np.pi / n)  # in [0, n]
        lo = np.minimum(np.floor(pos).astype(np.intp), n - 1)
        frac = (pos - lo).astype(np.float32)
        stack = np.stack([conv(b * np.pi / n) for b in range(n)])
        take = np.take_along_axis
        g = (1 - frac) * take(stack, lo[None], 0)[0]
        g += frac * take(stack, ((lo + 1) % n)[None], 0)[0]
    return np.clip(g / np.float32(geo["scale"]), -1.0, 1.0).astype(np.float32)


def multi_gabor(shape, *, frequencies, weights, orientations, bandwidth=0.8,
                impulses_per_cell=8, seed=0, direction=None, follow=None,
                n_orientations=8) -> np.ndarray:
    """Multi-frequency Gabor noise 𝒢(p) = Σ_k w_k G(p/λ_k, θ_k) (§3.4.5), in about [-1, 1].

    ``orientations[k]`` is θ_k in radians. With ``direction`` (an (H, W) angle field),
    components whose ``follow[k]`` is true are oriented by ``direction + θ_k`` instead,
    so that grain follows the contours (all of them when ``follow`` is None). The sum
    is divided by Σ|w_k|.
    """
    freqs, wts, thetas = list(frequencies), list(weights), list(orientations)
    if not (len(freqs) == len(wts) == len(thetas)):
        from ..errors import InputError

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
