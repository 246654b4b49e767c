/* Antialiased disks into an RGB24 image (disks.h).
 *
 * Why not cairo_arc + cairo_fill: cairo turns each disk into Bezier
 * curves, a polygon and a scan conversion, which made drawing a movie
 * frame of 2000 grains cost more than encoding it (docs/movie.md). A disk
 * here is one pass over its bounding box with a distance per pixel;
 * tests/test_movie.c checks its area and compares it with cairo's drawing
 * of the same disks. */
#include "io/disks.h"

#include <math.h>
#include <string.h>

static inline float clamp01(float a)
{
    return a < 0.0f ? 0.0f : a > 1.0f ? 1.0f : a;
}

/* The radius of the coverage ramp clamp(rho + 1/2 - dist) whose integral
 * over the plane is the disk's area pi r^2: pi (rho^2 + 1/12) while the
 * ramp's inner end rho - 1/2 is >= 0 (r >= 1/sqrt 3), pi (rho + 1/2)^3 / 3
 * below that. */
static float coverage_radius(double r)
{
    if (r >= 0.57735026918962576)
        return (float)sqrt(r * r - 1.0 / 12.0);
    return (float)(cbrt(3.0 * r * r) - 0.5);
}

static inline uint32_t blend(uint32_t p, float r, float g, float b, float a)
{
    const float pr = (float)(p >> 16 & 0xff), pg = (float)(p >> 8 & 0xff), pb = (float)(p & 0xff);
    const uint32_t nr = (uint32_t)(pr + (r - pr) * a + 0.5f), ng = (uint32_t)(pg + (g - pg) * a + 0.5f);
    const uint32_t nb = (uint32_t)(pb + (b - pb) * a + 0.5f);
    return nr << 16 | ng << 8 | nb;
}

void idm__draw_disk(const idm__canvas *c, double cx, double cy, double r, uint32_t rgb, bool outline)
{
    const double reach = r + (outline ? 0.3 : 0.0) + 1.0;
    int xa = (int)floor(cx - reach), xb = (int)ceil(cx + reach), ya = (int)floor(cy - reach),
        yb = (int)ceil(cy + reach);
    xa = xa < c->x0 ? c->x0 : xa;
    ya = ya < c->y0 ? c->y0 : ya;
    xb = xb > c->x1 ? c->x1 : xb;
    yb = yb > c->y1 ? c->y1 : yb;
    const float fr = (float)(rgb >> 16 & 0xff), fg = (float)(rgb >> 8 & 0xff), fb = (float)(rgb & 0xff);
    const float r_in = coverage_radius(outline ? r - 0.3 : r), r_out = coverage_radius(r + 0.3);
    for (int y = ya; y < yb; y++) {
        uint32_t *row = (uint32_t *)(void *)(c->data + (size_t)y * (size_t)c->stride);
        const float dy = (float)(y + 0.5 - cy);
        for (int x = xa; x < xb; x++) {
            const float dx = (float)(x + 0.5 - cx), d = sqrtf(dx * dx + dy * dy);
            const float a_in = clamp01(r_in + 0.5f - d);
            const float a_out = outline ? clamp01(r_out + 0.5f - d) : 0.0f;
            if (a_in <= 0.0f && a_out <= 0.0f)
                continue;
            uint32_t p = row[x];
            if (a_out > 0.0f)
                p = blend(p, 0.0f, 0.0f, 0.0f, 0.35f * a_out);
            if (a_in > 0.0f)
                p = blend(p, fr, fg, fb, a_in);
            row[x] = p;
        }
    }
}
