// texsketch: the further media's per-pixel primitives (pencil, ink hatching, marker,
// halftone, gouache, ink wash), one function per NumPy function of
// texsketch/stylization/_media.py, same parameter names and float arithmetic.
// Lines and passes are indexed by an integer m across them; a pixel visits the lines
// m = k0 .. k0 + n - 1 that can reach it, in increasing m.
#ifndef TEXSKETCH_MEDIA_H
#define TEXSKETCH_MEDIA_H
#include "hash.h"
#include "noise.h"
#include "pixel.h"
#include "primitives.h"
#include "color.h"

// centre of line m across the lines, px: (m + jitter (h(m, salt) - 1/2)) spacing
float ts_line_centre(float m, float spacing, float jitter, int salt, int seed)
{
    return (m + jitter * (to_unit(hash2((int)m, salt, seed)) - 0.5)) * spacing;
}

// one hatch layer: the largest pressure-weighted coverage of its lines at the pixel
float ts_hatch_lines(float x, float y, float across, float along, int follow, int layer,
                     float spacing, float width, float jitter, float pressure,
                     float pressure_scale, int seed)
{
    float reach = 0.5 * width + 0.5 + 0.5 * jitter * spacing;
    float k0 = floor((across - reach) / spacing);
    int n = (int)ceil(2.0 * reach / spacing) + 2;
    float half = 0.5 * width + 0.5;
    float best = 0.0;
    for (int i = 0; i < n; i++) {
        float m = k0 + i;
        float d = abs(across - ts_line_centre(m, spacing, jitter, layer, seed));
        float cov = clamp(half - d, 0.0, 1.0);
        if (pressure > 0.0) {
            float nz;
            if (follow)
                nz = simplex2(x / pressure_scale + 5.3 * m, y / pressure_scale, seed + 3);
            else
                nz = simplex2(along / pressure_scale, 7.31 * m + (0.5 + 101.7 * layer),
                              seed + 3);
            cov = cov * remap(nz, -1.0, 1.0, 1.0 - pressure, 1.0);
        }
        best = max(best, cov);
    }
    return best;
}

// hatching: up to three layers, layer k faded in as the tone passes thresholds[k];
// layers combine as 1 - prod(1 - c_k)
float hatch_layer(float x, float y, int lab, float contour_dist, float tone,
                  float angle0, float angle1, float angle2, int follow0, int follow1,
                  int follow2, float thr0, float thr1, float thr2, float softness,
                  float spacing, float width, float jitter, float wobble, float wobble_scale,
                  float pressure, float pressure_scale, float angle_jitter, int seed)
{
    float wob = 0.0;
    if (wobble > 0.0)
        wob = wobble * simplex2(x / wobble_scale, y / wobble_scale, seed + 5);
    float keep = 1.0;
    for (int k = 0; k < 3; k++) {
        float ang = k == 0 ? angle0 : (k == 1 ? angle1 : angle2);
        int fol = k == 0 ? follow0 : (k == 1 ? follow1 : follow2);
        float thr = k == 0 ? thr0 : (k == 1 ? thr1 : thr2);
        float gate = clamp((tone - thr) / softness, 0.0, 1.0);
        if (gate <= 0.0)
            continue;
        float across, along = 0.0;
        if (fol) {
            across = contour_dist + wob;
        } else {
            float phi = ang + angle_jitter * (2.0 * to_unit(hash2(lab, k, seed + 6)) - 1.0);
            float c = cos(phi), s = sin(phi);
            across = (y * c - x * s) + wob;
            along = x * c + y * s;
        }
        float best = ts_hatch_lines(x, y, across, along, fol, k, spacing, width, jitter,
                                    pressure, pressure_scale, seed);
        keep = keep * (1.0 - gate * best);
    }
    return 1.0 - keep;
}

// marker passes: the (anti-aliased) number of passes covering the pixel, and the
// coordinates across and along them
float marker_layer(float x, float y, int lab, float width, float overlap, float angle,
                   float angle_jitter, float jitter, int seed, output float across,
                   output float along)
{
    float phi = angle + angle_jitter * (2.0 * to_unit(hash2(lab, 0, seed + 6)) - 1.0);
    float c = cos(phi), s = sin(phi);
    across = y * c - x * s;
    along = x * c + y * s;
    float spacing = width * (1.0 - overlap);
    float reach = 0.5 * width + 0.5 + 0.5 * jitter * spacing;
    float k0 = floor((across - reach) / spacing);
    int n = (int)ceil(2.0 * reach / spacing) + 2;
    float half = 0.5 * width + 0.5;
    float count = 0.0;
    for (int i = 0; i < n; i++) {
        float m = k0 + i;
        float d = abs(across - ts_line_centre(m, spacing, jitter, lab, seed));
        count = count + clamp(half - d, 0.0, 1.0);
    }
    return count;
}

// amplitude-modulated dot screen: the dot of the nearest lattice point covers `share`
// of its cell
float screen_dots(float x, float y, float share, float spacing, float angle)
{
    float sh = clamp(share, 0.0, 1.0);
    if (!(sh > 0.0))
        return 0.0;
    float c = cos(angle), s = sin(angle);
    float u = (x * c + y * s) / spacing;
    float v = (y * c - x * s) / spacing;
    float d = hypot(u - rint_even(u), v - rint_even(v)) * spacing;
    float r = spacing * sqrt(sh / 3.14159274101);
    return clamp(r + 0.5 - d, 0.0, 1.0);
}

// a limited palette: hue to multiples of 360/n, saturation and lightness to k/(n - 1)
void limit_palette(int hues, int sats, int lights, output float hue, output float sat,
                   output float light)
{
    if (hues > 0) {
        float step = 360.0 / hues;
        hue = mod(rint_even(hue / step) * step, 360.0);
    }
    if (sats > 0)
        sat = rint_even(sat * (sats - 1)) / (sats - 1);
    if (lights > 0)
        light = rint_even(light * (lights - 1)) / (lights - 1);
}

// the base lightness moved toward the colour's luma (Rec. 601), remapped to a range
float value_lightness(float hue, float sat, float light, float mix, float lo, float hi)
{
    color c = hsl_to_rgb(hue, sat, light);
    float luma = 0.299 * c[0] + 0.587 * c[1] + 0.114 * c[2];
    luma = remap(luma, 0.0, 1.0, lo, hi);
    return light + mix * (luma - light);
}

// dry-brush gaps near the region's edge: paper where the grain exceeds a threshold that
// rises from `threshold` at the edge to 1 at `width` px inside, or at `reach` of the
// region's depth (M_dist) if that comes first
float drybrush(float g, float contour_dist, float dist, float strength, float width,
               float threshold, float reach)
{
    float depth = max(contour_dist / width, dist / reach);
    float thr = threshold + (1.0 - threshold) * depth;
    return clamp((g - thr) / 0.1, 0.0, 1.0) * strength;
}

// granulation: the wash is darker where the grain falls below `threshold` (pigment
// settling in the paper's valleys); the share of lightness lost
float granulation(float g, float strength, float threshold)
{
    return clamp((threshold - g) / 0.1, 0.0, 1.0) * strength;
}

#endif
