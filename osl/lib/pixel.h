// texsketch: the one uv <-> pixel mapping of the Blender renderer.
//
// The renderer frames a W x H plane whose UV square [0, 1]^2 covers the image exactly,
// one render pixel per texel. Pixel (x, y) = (column, row from the top) is the render
// pixel whose centre has u = (x + 0.5) / W, v = 1 - (y + 0.5) / H (Blender's v runs up).
// Textures are looked up at s = (x + 0.5) / W, t = (y + 0.5) / H (OIIO's t runs down,
// scanline 0 first), with closest-texel interpolation and zero filter width, so every
// lookup returns one stored float exactly.
#ifndef TEXSKETCH_PIXEL_H
#define TEXSKETCH_PIXEL_H

int pixel_x(point uv, int width) { return clamp((int)floor(uv[0] * width), 0, width - 1); }
int pixel_y(point uv, int height)
{
    return clamp(height - 1 - (int)floor(uv[1] * height), 0, height - 1);
}

color texel(string tex, int x, int y, int width, int height)
{
    return texture(tex, (x + 0.5) / width, (y + 0.5) / height, "interp", "closest",
                   "width", 0.0, "wrap", "clamp");
}

// np.rint: round half to even
float rint_even(float x)
{
    float r = floor(x + 0.5);
    if (r - x == 0.5 && mod(r, 2.0) != 0.0)
        r -= 1.0;
    return r;
}

#endif
