// texsketch: sparse-convolution Gabor noise (Lagae et al. 2009) with impulses on pixel
// centres, the per-pixel form of texsketch/stylization/_noise.py::gabor_noise.
//
// G(q) = sum_i w_i K(x_i - q) over the impulses x_i of the 3x3 lattice cells around the
// pixel q (cells are at least the kernel radius wide, so no impulse within reach is
// missed), K(d) = exp(-pi a^2 |d|^2) cos(2 pi F (d . omega)), zero where |d|^2 > r^2.
// The derived quantities (a, cell size, floor(r^2), 3 sigma) are computed from F, the
// bandwidth and the impulse count by gabor_geometry, the formulas of
// texsketch.stylization.gabor_geometry (float32 here, float64 there: the integers agree
// unless the radius is within float rounding of an integer).
#ifndef TEXSKETCH_GABOR_H
#define TEXSKETCH_GABOR_H
#include "hash.h"

float gabor_sum(int qx, int qy, float frequency, float theta, float a, int cell,
                int r2max, int impulses, int seed)
{
    float c = cos(theta), s = sin(theta);
    float env = -M_PI * a * a;
    float wave = 2.0 * M_PI * frequency;
    int ci0 = (int)floor((float)qx / cell), cj0 = (int)floor((float)qy / cell);
    float total = 0.0;
    for (int cj = cj0 - 1; cj <= cj0 + 1; cj++) {
        // impulses lie on the pixels [cj cell, cj cell + cell] (the last one if u cell
        // rounds up to cell): a cell whose nearest such pixel is beyond the radius has no
        // impulse within reach, and is skipped (the same sum)
        int ey = max(max(cj * cell - qy, qy - (cj * cell + cell)), 0);
        for (int ci = ci0 - 1; ci <= ci0 + 1; ci++) {
            int ex = max(max(ci * cell - qx, qx - (ci * cell + cell)), 0);
            if (ex * ex + ey * ey > r2max)
                continue;
            int hc = hash2(ci, cj, seed);
            for (int k = 0; k < impulses; k++) {
                int hx = lowbias32(hc ^ (3 * k));
                int hy = lowbias32(hc ^ (3 * k + 1));
                int dx = ci * cell + (int)floor(to_unit(hx) * cell) - qx;
                int dy = cj * cell + (int)floor(to_unit(hy) * cell) - qy;
                int d2 = dx * dx + dy * dy;
                if (d2 > r2max)
                    continue;
                int hw = lowbias32(hc ^ (3 * k + 2));  // the sign, of impulses in reach only
                float along = (float)dx * c + (float)dy * s;
                float kval = exp(env * (float)d2) * cos(wave * along);
                total += top_bit(hw) ? kval : -kval;
            }
        }
    }
    return total;
}

// one component G_k at pixel q, divided by three analytic standard deviations and
// clipped to [-1, 1]; with `follow`, oriented by phi + theta and interpolated between
// `bins` orientations in [0, pi) as the NumPy mirror does
// a = bandwidth F; radius where the envelope falls below 5 %; cell = ceil(radius);
// r2max = floor(radius^2); scale = 3 analytic standard deviations of G
void gabor_geometry(float frequency, float bandwidth, int impulses, output float a,
                    output int cell, output int r2max, output float scale)
{
    a = bandwidth * frequency;
    float radius = sqrt(-log(0.05) / M_PI) / a;
    cell = max(1, (int)ceil(radius));
    r2max = (int)floor(radius * radius);
    float density = (float)impulses / (cell * cell);
    float sd = sqrt(density * (1.0 + exp(-2.0 * M_PI * frequency * frequency / (a * a))) /
                    (4.0 * a * a));
    scale = 3.0 * sd;
}

float gabor_component(int qx, int qy, float phi, float frequency, float theta, int follow,
                      int bins, float a, int cell, int r2max, float scale, int impulses,
                      int seed)
{
    float g;
    if (follow) {
        float orient = phi + theta;
        float pos = mod(orient, M_PI) / (M_PI / bins);
        int lo = min((int)floor(pos), bins - 1);
        float frac = pos - lo;
        float g0 = gabor_sum(qx, qy, frequency, lo * M_PI / bins, a, cell, r2max,
                             impulses, seed);
        float g1 = gabor_sum(qx, qy, frequency, ((lo + 1) % bins) * M_PI / bins, a, cell,
                             r2max, impulses, seed);
        g = (1.0 - frac) * g0 + frac * g1;
    } else {
        g = gabor_sum(qx, qy, frequency, theta, a, cell, r2max, impulses, seed);
    }
    return clamp(g / scale, -1.0, 1.0);
}

#endif
