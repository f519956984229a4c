// texsketch: 2-D simplex noise and fBm, the NumPy mirror texsketch/stylization/_noise.py
// (same float32 operations in the same order; no built-in noise()).
#ifndef TEXSKETCH_NOISE_H
#define TEXSKETCH_NOISE_H
#include "hash.h"

#define TS_F2 0.36602541804
#define TS_G2 0.21132487059

// the eight unit gradients at multiples of 45 degrees, as float32 cos/sin of k*pi/4
float ts_grad_x(int k)
{
    float g[8] = {1.0, 0.70710676908, 6.123234263e-17, -0.70710676908,
                  -1.0, -0.70710676908, -1.8369701465e-16, 0.70710676908};
    return g[k];
}
float ts_grad_y(int k)
{
    float g[8] = {0.0, 0.70710676908, 1.0, 0.70710676908,
                  1.2246468526e-16, -0.70710676908, -1.0, -0.70710676908};
    return g[k];
}

float ts_simplex_corner(float dx, float dy, int i, int j, int seed)
{
    int k = hash2(i, j, seed) & 7;
    float tt = 0.5 - dx * dx - dy * dy;
    tt = max(tt, 0.0);
    float tt2 = tt * tt;
    return tt2 * tt2 * (ts_grad_x(k) * dx + ts_grad_y(k) * dy);
}

// N(x, y; seed): Gustavson's 2-D simplex noise in about [-1, 1]
float simplex2(float x, float y, int seed)
{
    float s = (x + y) * TS_F2;
    float i = floor(x + s);
    float j = floor(y + s);
    float t = (i + j) * TS_G2;
    float x0 = x - (i - t);
    float y0 = y - (j - t);
    float i1 = x0 > y0 ? 1.0 : 0.0;
    float j1 = 1.0 - i1;
    float x1 = x0 - i1 + TS_G2;
    float y1 = y0 - j1 + TS_G2;
    float x2 = x0 - 1.0 + 2.0 * TS_G2;
    float y2 = y0 - 1.0 + 2.0 * TS_G2;
    int ii = (int)i, jj = (int)j;
    float total = 0.0;
    total += ts_simplex_corner(x0, y0, ii, jj, seed);
    total += ts_simplex_corner(x1, y1, ii + (int)i1, jj + (int)j1, seed);
    total += ts_simplex_corner(x2, y2, ii + 1, jj + 1, seed);
    return 99.204 * total;
}

// fractal sum of simplex octaves, normalised to about [-1, 1]
float fbm(float x, float y, int seed, int octaves, float lacunarity, float gain)
{
    float total = 0.0, amp = 1.0, freq = 1.0, norm = 0.0;
    for (int k = 0; k < octaves; k++) {
        total += amp * simplex2(x * freq, y * freq, seed + 7919 * k);
        norm += amp;
        amp *= gain;
        freq *= lacunarity;
    }
    return total / max(norm, 1e-6);
}

#endif
