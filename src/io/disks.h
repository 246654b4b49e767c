/* Internal to src/io: antialiased disks drawn straight into the pixels of a
 * cairo RGB24 image (render.c), for the grains of a picture. */
#ifndef IMPACTDEM_SRC_IO_DISKS_H
#define IMPACTDEM_SRC_IO_DISKS_H

#include <stdbool.h>
#include <stdint.h>

/* The pixels of an image and the rectangle drawing is clipped to. */
typedef struct idm__canvas {
    unsigned char *data;       /* cairo RGB24: 0x00RRGGBB native-endian words */
    int stride;                /* bytes per row */
    int x0, y0, x1, y1;        /* clip: pixels x0 <= x < x1, y0 <= y < y1 */
} idm__canvas;

/* A disk of centre (cx, cy) and radius r (pixels, y down) in colour rgb
 * (0xRRGGBB) over what is there; with `outline`, a dark ring 0.6 px wide
 * (black at 35 % opacity) centred on its edge, as cairo's stroke drew it. A
 * pixel is covered by its distance to the centre (clamp(r + 1/2 - dist)),
 * blended in the image's sRGB values like cairo's OVER. */
void idm__draw_disk(const idm__canvas *c, double cx, double cy, double r, uint32_t rgb, bool outline);

#endif
