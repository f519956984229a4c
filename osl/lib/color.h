// texsketch: HSL -> RGB, the CSS Color 4 sector formula of texsketch.color.hsl_to_rgb
#ifndef TEXSKETCH_COLOR_H
#define TEXSKETCH_COLOR_H

float ts_hsl_channel(float h12, float n, float l, float a)
{
    float k = h12 + n;
    if (k >= 12.0)
        k -= 12.0;
    float t = min(min(k - 3.0, 9.0 - k), 1.0);
    return l - a * max(-1.0, t);
}

color hsl_to_rgb(float hue, float sat, float light)
{
    float h = mod(hue, 360.0) / 360.0;
    float s = clamp(sat, 0.0, 1.0), l = clamp(light, 0.0, 1.0);
    float a = s * min(l, 1.0 - l);
    float h12 = 12.0 * h;
    return color(ts_hsl_channel(h12, 0.0, l, a), ts_hsl_channel(h12, 8.0, l, a),
                 ts_hsl_channel(h12, 4.0, l, a));
}

#endif
