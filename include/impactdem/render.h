/* impactdem: pictures of a bed or a world: disks drawn with cairo into a PNG.
 *
 * The picture has y up, the side walls and the floor drawn, the projectile
 * drawn distinctly (dark, outlined, on top), and a legend strip under the
 * box with the colour bar of the quantity, its range and a label. The PNG is
 * written to a temporary file and renamed when complete.
 */
#ifndef IMPACTDEM_RENDER_H
#define IMPACTDEM_RENDER_H

#include <stdbool.h>
#include <stdint.h>

#include "impactdem/bed.h"
#include "impactdem/status.h"
#include "impactdem/world.h"

typedef enum idm_color_mode {
    IDM_COLOR_SPEED = 0,    /* |v|, from 0 to the largest speed (or a fixed range) */
    IDM_COLOR_PRESSURE = 1, /* contact pressure proxy (N/m), 0 to its 99th percentile (or fixed) */
    IDM_COLOR_ID = 2,       /* a distinct colour per grain id               */
    IDM_COLOR_SPIN = 3      /* angular velocity (rad/s, counterclockwise positive), a diverging map
                               symmetric about 0, to the 99th percentile of |w| (or a fixed range);
                               frictional runs only: frictionless grains do not turn */
} idm_color_mode;

/* One picture's worth of data; arrays of n entries, not owned. */
typedef struct idm_frame {
    int n;
    const double *x, *y, *r, *vx, *vy;
    const double *pressure;  /* may be NULL (then IDM_COLOR_PRESSURE is refused) */
    const double *spin;      /* rad/s; may be NULL (then IDM_COLOR_SPIN is refused) */
    const uint32_t *id;      /* may be NULL (then the array index is used)       */
    double width;            /* box width (m)                                    */
    double view_height;      /* height shown above the floor (m); <= 0: fit      */
    int has_projectile;
    double px, py, pr;       /* projectile centre and radius (m)                 */
    const char *label;       /* legend text; may be NULL                         */
    const double *speed;     /* per grain |v| (m/s); NULL: from vx, vy           */
    /* a fixed colour range: the quantity mapped from color_lo to color_hi,
     * the same in every frame of a movie; color_hi <= color_lo (zeros): the
     * range of this frame alone, as the modes above say */
    double color_lo, color_hi;
    const char *overlay;     /* text at the top left of the box (time, depth,
                                speed of a movie frame); NULL: none          */
} idm_frame;

/* An image in memory: cairo's RGB24, one 32-bit native-endian word per
 * pixel, 0x00RRGGBB; `stride` bytes per row. */
typedef struct idm_image {
    int width, height, stride;
    unsigned char *data;
} idm_image;

/* "speed", "pressure", "id", "spin" <-> mode; parse returns false on other names. */
bool idm_color_mode_parse(const char *name, idm_color_mode *mode);
const char *idm_color_mode_name(idm_color_mode mode);

/* Draw the frame into a PNG `width_px` pixels wide (16 .. 16384); the
 * height follows from the aspect ratio of width x view_height. */
idm_status idm_render_png(const idm_frame *f, idm_color_mode mode, int width_px, const char *path);

/* The same picture into memory. With img->data NULL, a new image (the
 * caller frees it with idm_image_free); otherwise drawn over img's pixels,
 * which must have the picture's width and height (a movie draws every
 * frame into one buffer). */
idm_status idm_render_image(const idm_frame *f, idm_color_mode mode, int width_px, idm_image *img);
void idm_image_free(idm_image *img);

/* The colour range a picture of `f` in `mode` uses: the fixed one when
 * given, else this frame's (speed: 0 to the largest; pressure: 0 to the
 * 99th percentile; spin: -S to S, S the 99th percentile of |w|; 1 when all
 * is zero). The id mode has none: 0 and 1. */
idm_status idm_render_color_range(const idm_frame *f, idm_color_mode mode, double *lo, double *hi);

/* Picture of a world (grains, walls, projectile if active), the pressure
 * from idm_world_contact_pressure (which may re-sort the grains). */
idm_status idm_render_world(idm_world *w, idm_color_mode mode, int width_px, double view_height,
                            const char *label, const char *path);

/* Picture of a bed (no projectile); the pressure, when asked for, through
 * a world built from the bed with its own parameters. */
idm_status idm_render_bed(const idm_bed *bed, idm_color_mode mode, int width_px, double view_height,
                          const char *label, const char *path);

/* Release the global caches of cairo and fontconfig that drawing text
 * fills (they otherwise live until exit, which leak checkers report). Call
 * at most once, before exit, after the last picture. */
void idm_render_release_caches(void);

#endif
