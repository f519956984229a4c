// texsketch: shader components of paper section 3.4.1-3.4.4, one function per NumPy
// function of texsketch/stylization/_primitives.py, same parameter names.
// Lattice formulas use (x, y) = (column, row) pixel coordinates; a pixel's centre is at
// its integer index.
#ifndef TEXSKETCH_PRIMITIVES_H
#define TEXSKETCH_PRIMITIVES_H
#include "hash.h"
#include "noise.h"
#include "pixel.h"

// 3.4.1: theta(p) = 2 pi a(p) - pi, u(p) = (cos theta, sin theta); a = M_dir / 255
float direction_angle(float a) { return 6.28318548203 * a - 3.14159274101; }

// 3.4.4: Q(v, L) = floor(v / delta) delta, delta = 1 / (L - 1); L < 2 leaves v unchanged.
// mode 1 ("all"): L equal bins of [0, 1], min(floor(v L), L - 1) delta
float quantize(float v, int levels, int mode)
{
    if (levels < 2)
        return v;
    float delta = 1.0 / (levels - 1);
    if (mode == 1) {
        float k = min(floor(v * levels), (float)(levels - 1));
        return max(k, 0.0) * delta;
    }
    return floor(v / delta + 1e-5) * delta;
}

// Q(v, L) with each step between levels a smoothstep `width` px wide, measured with the
// local gradient |grad x| of x = v * scale (central differences, one-sided at the image
// edges, as numpy.gradient): texsketch.stylization.smooth_quantize
// (gx, gy: the gradient of x = v * smooth_quantize_scale(levels, mode), per px)
float smooth_quantize_scale(int levels, int mode) { return mode == 1 ? levels : levels - 1; }

float smooth_quantize(float v, float gx, float gy, int levels, float width, int mode)
{
    if (levels < 2 || width <= 0.0)
        return quantize(v, levels, mode);
    float x = v * smooth_quantize_scale(levels, mode);
    float grad = max(hypot(gx, gy), 1e-4);
    float n = rint_even(x);
    float d = (x - n) / grad / width + 0.5;
    float t = clamp(d, 0.0, 1.0);
    t = t * t * (3.0 - 2.0 * t);
    float level = clamp(n - 1.0 + t, 0.0, levels - 1.0);
    if (!(abs(x - n) <= grad * (width * 0.5)))
        level = min(floor(mode == 1 ? x : x + 1e-5), levels - 1.0);
    return level / (levels - 1.0);
}

// 3.4.4: remap(v, A, B, m, M) = m + (M - m)(v - A) / (B - A)
float remap(float v, float A, float B, float m, float M)
{
    return m + (M - m) * (v - A) / (B - A);
}

// region label at (x, y) (nearest pixel), 0 outside the image; the label texture holds
// the region id in its first channel
int label_at(string tex, float x, float y, int width, int height)
{
    int xi = (int)rint_even(x), yi = (int)rint_even(y);
    if (xi < 0 || xi >= width || yi < 0 || yi >= height)
        return 0;
    color c = texel(tex, xi, yi, width, height);
    return (int)c[0];
}

// a(p) at the nearest pixel to (x, y), clipped to the image; second channel
float dir_at(string tex, float x, float y, int width, int height)
{
    int xi = clamp((int)rint_even(x), 0, width - 1);
    int yi = clamp((int)rint_even(y), 0, height - 1);
    color c = texel(tex, xi, yi, width, height);
    return c[1];
}

// The lattice cells k that can reach pixel coordinate p: k * spacing + offset within
// `reach` px of p, and inside the lattice of the NumPy mirror (_lattice: the image plus
// `margin`, `size` px wide)
void lattice_range(int p, float reach, float spacing, float offset, float margin, int size,
                   output int lo, output int hi)
{
    lo = max((int)floor(-margin / spacing), (int)floor((p - reach - offset) / spacing));
    hi = min((int)ceil((size + margin) / spacing), (int)ceil((p + reach - offset) / spacing));
}

// 3.4.3 stochastic dots: the coverage at pixel (px, py) of region `lab`, the maximum
// over every dot of the lattice whose (2R+1)^2 window holds the pixel
float dot_layer(int px, int py, int lab, string tex, int width, int height, float spacing,
                float tau_p, float eta, float r0, float noise_scale, float r_min, int seed)
{
    if (tau_p <= 0.0 || r0 <= 0.0 || lab <= 0)
        return 0.0;
    float margin = eta + r0 + 1.0;
    int R = (int)ceil(r0 + 1.0);
    float reach = R + eta + 2.0;
    int i0, i1, j0, j1;
    lattice_range(px, reach, spacing, 0.5 * spacing, margin, width, i0, i1);
    lattice_range(py, reach, spacing, 0.5 * spacing, margin, height, j0, j1);
    float best = 0.0;
    for (int j = j0; j <= j1; j++) {
        for (int i = i0; i <= i1; i++) {
            if (!(to_unit(hash2(i, j, seed)) < tau_p))
                continue;
            float cx = (i + 0.5) * spacing, cy = (j + 0.5) * spacing;
            float qx = cx + eta * simplex2(i + 0.5, j + 0.5, seed + 1);
            float qy = cy + eta * simplex2(i + 0.5, j + 0.5, seed + 2);
            int wx = (int)rint_even(qx), wy = (int)rint_even(qy);
            if (abs(px - wx) > R || abs(py - wy) > R)
                continue;
            if (label_at(tex, qx, qy, width, height) != lab)
                continue;
            float r = r0 * remap(simplex2(cx / noise_scale, cy / noise_scale, seed + 3),
                                 -1.0, 1.0, r_min, 1.0);
            float cov = clamp(r + 0.5 - hypot(px - qx, py - qy), 0.0, 1.0);
            best = max(best, cov);
        }
    }
    return best;
}

// distance from (px, py) to the segment a-b and the position t in [0, 1] along it
float ts_segment(float px, float py, float ax, float ay, float bx, float by,
                 output float t)
{
    float ex = bx - ax, ey = by - ay;
    float ll = max(ex * ex + ey * ey, 1e-6);
    t = clamp(((px - ax) * ex + (py - ay) * ey) / ll, 0.0, 1.0);
    return hypot(px - ax - t * ex, py - ay - t * ey);
}

// 3.4.3 contour-aligned strokes: x0 on the lattice (jittered), bent once at the midpoint
// to the direction there, tapered, clipped to the region of x0; coverage at (px, py)
float stroke_layer(int px, int py, int lab, string tex, int width, int height,
                   float spacing_x, float spacing_y, float tau_p, float length, float stroke_width,
                   float eta, float min_length, float taper, float strength_min, int seed)
{
    if (tau_p <= 0.0 || length <= 0.0 || stroke_width <= 0.0 || lab <= 0)
        return 0.0;
    float margin = eta + 1.0;
    int R = (int)ceil(0.5 * length + 0.5 * stroke_width + 1.0);
    float reach = R + 0.5 * length + eta + 2.0;
    int i0, i1, j0, j1;
    lattice_range(px, reach, spacing_x, 0.0, margin, width, i0, i1);
    lattice_range(py, reach, spacing_y, 0.0, margin, height, j0, j1);
    float best = 0.0;
    for (int j = j0; j <= j1; j++) {
        for (int i = i0; i <= i1; i++) {
            if (!(to_unit(hash2(i, j, seed)) < tau_p))
                continue;
            float x0 = i * spacing_x + eta * simplex2(i + 0.5, j + 0.5, seed + 1);
            float y0 = j * spacing_y + eta * simplex2(i + 0.5, j + 0.5, seed + 2);
            float n = remap(simplex2(x0 / spacing_x + 0.31, y0 / spacing_y + 0.71, seed + 3),
                            -1.0, 1.0, min_length, 1.0);
            float half = 0.5 * length * n;
            // the midpoint is within `half` of the start, so a start further than
            // R + 0.5 + half (+ 1 for rounding) from the pixel fails the window test
            // below: skip the texture lookups (the result is the same)
            float slack = R + 1.5 + half;
            if (abs(px - x0) > slack || abs(py - y0) > slack)
                continue;
            if (label_at(tex, x0, y0, width, height) != lab)
                continue;
            float a0 = dir_at(tex, x0, y0, width, height);
            float th = direction_angle(a0);
            float ux = cos(th), uy = sin(th);
            float xm = x0 + half * ux, ym = y0 + half * uy;
            int wx = (int)rint_even(xm), wy = (int)rint_even(ym);
            if (abs(px - wx) > R || abs(py - wy) > R)
                continue;
            float am = dir_at(tex, xm, ym, width, height);
            float tm = direction_angle(am);
            float vx = cos(tm), vy = sin(tm);
            // tangents are +-: flip where v turns by more than 90 degrees from u (u.v < 0),
            // decided on the encoded angles so that exact perpendiculars never flip
            float turn = am - a0;
            if (turn < 0.0)
                turn = turn + 1.0;
            if (turn > 0.25 && turn < 0.75) {
                vx = -vx;
                vy = -vy;
            }
            float x1 = xm + half * vx, y1 = ym + half * vy;
            float strength = remap(to_unit(hash2(i, j, seed + 4)), 0.0, 1.0, strength_min, 1.0);
            float t0, t1;
            float d0 = ts_segment(px, py, x0, y0, xm, ym, t0);
            float d1 = ts_segment(px, py, xm, ym, x1, y1, t1);
            float d = d0 <= d1 ? d0 : d1;
            float t = d0 <= d1 ? 0.5 * t0 : 0.5 + 0.5 * t1;
            float pressure = (1.0 - taper) + taper * sin(M_PI * t);
            float core = clamp(0.5 * stroke_width + 0.5 - d, 0.0, 1.0);
            best = max(best, core * pressure * strength);
        }
    }
    return best;
}

#endif
