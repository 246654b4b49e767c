/* Pictures of beds and worlds with cairo (include/impactdem/render.h).
 *
 * Layout, top to bottom: a margin, the box (view_height tall, y up: the
 * floor at the bottom), a margin, and a legend strip with the colour bar,
 * the range of the quantity and the label. Colour maps are sampled from
 * matplotlib's viridis (speed) and inferno (pressure).
 */
#include "impactdem/render.h"

#include <cairo.h>
#include <dlfcn.h>
#include <limits.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "core/fail.h"
#include "io/disks.h"
#include "io/io_internal.h"
#include "util/median.h"

enum { MAX_PX = 16384, MIN_PX = 16 };

typedef struct rgb {
    double r, g, b;
} rgb;

/* 9 samples at t = 0, 1/8, ..., 1 (sRGB 0..255) */
static const unsigned char VIRIDIS[9][3] = {{68, 1, 84},    {71, 45, 123},  {59, 82, 139},
                                            {44, 114, 142}, {33, 145, 140}, {40, 174, 128},
                                            {94, 201, 98},  {173, 220, 48}, {253, 231, 37}};
static const unsigned char INFERNO[9][3] = {{0, 0, 4},      {31, 12, 72},   {85, 15, 109},
                                            {136, 34, 106}, {186, 54, 85},  {227, 89, 51},
                                            {249, 140, 10}, {249, 201, 50}, {252, 255, 164}};

/* ColorBrewer's RdBu reversed (blue negative, white 0, red positive), for
 * signed quantities */
static const unsigned char BLUE_RED[9][3] = {{33, 102, 172},  {67, 147, 195},  {146, 197, 222},
                                             {209, 229, 240}, {247, 247, 247}, {253, 219, 199},
                                             {244, 165, 130}, {214, 96, 77},   {178, 24, 43}};

static rgb colormap(const unsigned char (*map)[3], double t)
{
    if (!(t > 0))
        t = 0;
    if (t > 1)
        t = 1;
    double u = t * 8.0;
    int k = (int)u;
    if (k > 7)
        k = 7;
    double a = u - k;
    rgb c = {((1 - a) * map[k][0] + a * map[k + 1][0]) / 255.0, ((1 - a) * map[k][1] + a * map[k + 1][1]) / 255.0,
             ((1 - a) * map[k][2] + a * map[k + 1][2]) / 255.0};
    return c;
}

/* A well-spread colour per id: golden-ratio hues. */
static rgb id_color(uint32_t id)
{
    double h = fmod(id * 0.6180339887498949, 1.0) * 6.0, s = 0.65, v = 0.92;
    int i = (int)h;
    double f = h - i, p = v * (1 - s), q = v * (1 - s * f), t = v * (1 - s * (1 - f));
    switch (i % 6) {
    case 0: return (rgb){v, t, p};
    case 1: return (rgb){q, v, p};
    case 2: return (rgb){p, v, t};
    case 3: return (rgb){p, q, v};
    case 4: return (rgb){t, p, v};
    default: return (rgb){v, p, q};
    }
}

bool idm_color_mode_parse(const char *name, idm_color_mode *mode)
{
    static const char *const names[] = {"speed", "pressure", "id", "spin"};
    for (int i = 0; i < 4; i++)
        if (strcmp(name, names[i]) == 0) {
            *mode = (idm_color_mode)i;
            return true;
        }
    return false;
}

const char *idm_color_mode_name(idm_color_mode mode)
{
    switch (mode) {
    case IDM_COLOR_SPEED: return "speed";
    case IDM_COLOR_PRESSURE: return "pressure";
    case IDM_COLOR_ID: return "id";
    case IDM_COLOR_SPIN: return "spin";
    }
    return "unknown";
}

static double grain_speed(const idm_frame *f, int i)
{
    return f->speed ? f->speed[i] : hypot(f->vx[i], f->vy[i]);
}

/* Upper end of a frame's own colour scale: the largest speed, or the 99th
 * percentile of the pressure (a few grains at the floor would otherwise
 * wash out the picture) or of |spin| (a few rattlers spin fast); 1 when
 * everything is zero. */
static idm_status frame_scale(const idm_frame *f, idm_color_mode mode, double *vmax)
{
    *vmax = 0.0;
    if (mode == IDM_COLOR_SPEED) {
        for (int i = 0; i < f->n; i++) {
            double v = grain_speed(f, i);
            if (isfinite(v) && v > *vmax)
                *vmax = v;
        }
    } else if ((mode == IDM_COLOR_PRESSURE || mode == IDM_COLOR_SPIN) && f->n > 0) {
        double *s = malloc((size_t)f->n * sizeof *s);
        if (!s)
            return idm_fail(IDM_ERR_MEMORY, "out of memory rendering %d grains", f->n);
        int m = 0;
        const double *q = mode == IDM_COLOR_SPIN ? f->spin : f->pressure;
        for (int i = 0; i < f->n; i++)
            if (isfinite(q[i]))
                s[m++] = fabs(q[i]);
        if (m > 0) {
            qsort(s, (size_t)m, sizeof *s, idm__cmp_double);
            *vmax = s[(int)floor(0.99 * (m - 1))];
            if (!(*vmax > 0))
                *vmax = s[m - 1];
        }
        free(s);
    }
    if (!(*vmax > 0))
        *vmax = 1.0;
    return IDM_OK;
}

idm_status idm_render_color_range(const idm_frame *f, idm_color_mode mode, double *lo, double *hi)
{
    *lo = 0.0;
    *hi = 1.0;
    if (mode == IDM_COLOR_ID)
        return IDM_OK;
    if (isfinite(f->color_lo) && isfinite(f->color_hi) && f->color_hi > f->color_lo) {
        *lo = f->color_lo;
        *hi = f->color_hi;
        return IDM_OK;
    }
    idm_status st = frame_scale(f, mode, hi);
    if (mode == IDM_COLOR_SPIN)
        *lo = -*hi;
    return st;
}

static rgb grain_color(const idm_frame *f, idm_color_mode mode, int i, double lo, double hi)
{
    switch (mode) {
    case IDM_COLOR_SPEED: return colormap(VIRIDIS, (grain_speed(f, i) - lo) / (hi - lo));
    case IDM_COLOR_PRESSURE: return colormap(INFERNO, (f->pressure[i] - lo) / (hi - lo));
    case IDM_COLOR_SPIN: return colormap(BLUE_RED, (f->spin[i] - lo) / (hi - lo));
    default: return id_color(f->id ? f->id[i] : (uint32_t)i);
    }
}

/* cairo refuses text that is not UTF-8 (and then stops drawing): keep only
 * ASCII printable characters of a label that is not valid UTF-8. */
static void safe_text(const char *in, char *out, size_t size)
{
    snprintf(out, size, "%s", in ? in : "");
    const unsigned char *s = (const unsigned char *)out;
    bool valid = true;
    while (*s && valid) {
        int extra = *s < 0x80 ? 0 : (*s >> 5) == 6 ? 1 : (*s >> 4) == 14 ? 2 : (*s >> 3) == 30 ? 3 : -1;
        if (extra < 0)
            valid = false;
        s++;
        for (int k = 0; k < extra && valid; k++, s++)
            if ((*s & 0xc0) != 0x80)
                valid = false;
    }
    if (!valid)
        for (char *p = out; *p; p++)
            if ((unsigned char)*p >= 0x80 || (unsigned char)*p < 0x20)
                *p = '?';
}

typedef struct png_sink {
    FILE *f;
} png_sink;

static cairo_status_t png_write(void *closure, const unsigned char *data, unsigned int length)
{
    png_sink *s = closure;
    return fwrite(data, 1, length, s->f) == length ? CAIRO_STATUS_SUCCESS : CAIRO_STATUS_WRITE_ERROR;
}

/* Text on a translucent white box at (x, y) (its top left), font size fs:
 * legible over grains of any colour. */
static void draw_overlay(cairo_t *cr, const char *text, double x, double y, double fs)
{
    char safe[512];
    safe_text(text, safe, sizeof safe);
    cairo_save(cr);
    cairo_select_font_face(cr, "sans-serif", CAIRO_FONT_SLANT_NORMAL, CAIRO_FONT_WEIGHT_BOLD);
    cairo_set_font_size(cr, fs);
    cairo_text_extents_t e;
    cairo_text_extents(cr, safe, &e);
    const double pad = 0.3 * fs;
    cairo_rectangle(cr, x, y + pad, e.x_advance + 2 * pad, 1.3 * fs + pad);
    cairo_set_source_rgba(cr, 1, 1, 1, 0.8);
    cairo_fill(cr);
    cairo_set_source_rgb(cr, 0, 0, 0);
    cairo_move_to(cr, x + pad, y + pad + 1.05 * fs);
    cairo_show_text(cr, safe);
    cairo_restore(cr);
}

static double fit_height(const idm_frame *f)
{
    double top = 0.0;
    for (int i = 0; i < f->n; i++)
        if (isfinite(f->y[i] + f->r[i]))
            top = fmax(top, f->y[i] + f->r[i]);
    if (f->has_projectile && isfinite(f->py + f->pr))
        top = fmax(top, f->py + f->pr);
    return top > 0 ? 1.05 * top : f->width;
}

/* Draw the frame into a new cairo surface (*out): over the pixels of
 * `into` when it has some (they must have the picture's size), else its
 * own. `path` names the picture in messages. */
static idm_status draw(const idm_frame *f, idm_color_mode mode, int width_px, const char *path, const idm_image *into,
                       cairo_surface_t **out)
{
    *out = NULL;
    if (!f || f->n < 0 || (f->n > 0 && (!f->x || !f->y || !f->r)))
        return idm_fail(IDM_ERR_ARGUMENT, "cannot render '%s': no grain positions or radii", path);
    if (mode != IDM_COLOR_SPEED && mode != IDM_COLOR_PRESSURE && mode != IDM_COLOR_ID && mode != IDM_COLOR_SPIN)
        return idm_fail(IDM_ERR_ARGUMENT, "cannot render '%s': unknown colour mode %d", path, (int)mode);
    if (mode == IDM_COLOR_SPIN && f->n > 0 && !f->spin)
        return idm_fail(IDM_ERR_ARGUMENT,
                        "cannot render '%s': colour by spin needs the grains' spins, which only a frictional run "
                        "has (friction.mu > 0)", path);
    if (mode == IDM_COLOR_SPEED && f->n > 0 && !f->speed && (!f->vx || !f->vy))
        return idm_fail(IDM_ERR_ARGUMENT, "cannot render '%s': colour by speed needs velocities", path);
    if (mode == IDM_COLOR_PRESSURE && f->n > 0 && !f->pressure)
        return idm_fail(IDM_ERR_ARGUMENT, "cannot render '%s': colour by pressure needs the pressure", path);
    if (!(isfinite(f->width) && f->width > 0))
        return idm_fail(IDM_ERR_ARGUMENT, "cannot render '%s': box width %g is not positive", path, f->width);
    if (width_px < MIN_PX || width_px > MAX_PX)
        return idm_fail(IDM_ERR_ARGUMENT, "cannot render '%s': width %d px must be between %d and %d", path,
                        width_px, MIN_PX, MAX_PX);
    double view_h = f->view_height > 0 ? f->view_height : fit_height(f);
    if (!isfinite(view_h))
        return idm_fail(IDM_ERR_ARGUMENT, "cannot render '%s': view height %g is not finite", path, view_h);

    const double margin = fmax(4.0, floor(width_px / 100.0));
    const double pw = width_px - 2 * margin, scale = pw / f->width;
    const double fs = fmin(18.0, fmax(9.0, width_px / 60.0));
    const double legend = ceil(2.2 * fs);
    const double ph_d = ceil(view_h * scale);
    if (!(ph_d >= 1 && ph_d + 2 * margin + legend <= MAX_PX))
        return idm_fail(IDM_ERR_ARGUMENT,
                        "cannot render '%s': a view %g m high over a box %g m wide would be %.0f px tall at %d px "
                        "wide (at most %d)",
                        path, view_h, f->width, ph_d + 2 * margin + legend, width_px, MAX_PX);
    const int ph = (int)ph_d, height_px = (int)(ph + 2 * margin + legend);
    double lo, hi;
    idm_status st = idm_render_color_range(f, mode, &lo, &hi);
    if (st != IDM_OK)
        return st;

    cairo_surface_t *surf;
    if (into && into->data) {
        if (into->width != width_px || into->height != height_px)
            return idm_fail(IDM_ERR_ARGUMENT, "cannot render '%s': the picture is %d x %d px, its image %d x %d", path,
                            width_px, height_px, into->width, into->height);
        surf = cairo_image_surface_create_for_data(into->data, CAIRO_FORMAT_RGB24, width_px, height_px, into->stride);
    } else {
        surf = cairo_image_surface_create(CAIRO_FORMAT_RGB24, width_px, height_px);
    }
    cairo_t *cr = cairo_create(surf);
    cairo_set_source_rgb(cr, 1, 1, 1);
    cairo_paint(cr);

    /* the grains, straight into the pixels (io/disks.c), clipped to the box */
    const double x0 = margin, y0 = margin + ph; /* pixel of the origin */
    cairo_surface_flush(surf);
    const idm__canvas canvas = {cairo_image_surface_get_data(surf), cairo_image_surface_get_stride(surf),
                                (int)margin, (int)margin, (int)(margin + pw), (int)y0};
    for (int i = 0; i < f->n; i++) {
        double cx = x0 + f->x[i] * scale, cy = y0 - f->y[i] * scale, rr = f->r[i] * scale;
        if (!isfinite(cx) || !isfinite(cy) || !(rr > 0) || !isfinite(rr))
            continue;
        if (cy + rr < margin || cy - rr > y0) /* outside the view */
            continue;
        rgb c = grain_color(f, mode, i, lo, hi);
        const uint32_t packed = (uint32_t)lround(255 * c.r) << 16 | (uint32_t)lround(255 * c.g) << 8 |
                                (uint32_t)lround(255 * c.b);
        idm__draw_disk(&canvas, cx, cy, rr, packed, rr >= 3.0);
    }
    cairo_surface_mark_dirty(surf);
    cairo_save(cr);
    cairo_rectangle(cr, margin, margin, pw, ph);
    cairo_clip(cr);
    if (f->has_projectile && isfinite(f->px) && isfinite(f->py) && f->pr > 0) {
        double cx = x0 + f->px * scale, cy = y0 - f->py * scale, rr = f->pr * scale;
        cairo_arc(cr, cx, cy, rr, 0, 2 * M_PI);
        cairo_set_source_rgb(cr, 0.55, 0.55, 0.58);
        cairo_fill_preserve(cr);
        cairo_set_source_rgb(cr, 0, 0, 0);
        cairo_set_line_width(cr, fmax(1.5, rr * 0.05));
        cairo_stroke(cr);
    }
    cairo_restore(cr);

    /* walls and floor, just outside the box so they hide no grain */
    const double lw = fmax(2.0, margin / 2);
    cairo_set_source_rgb(cr, 0.25, 0.25, 0.25);
    cairo_set_line_width(cr, lw);
    cairo_move_to(cr, x0 - lw / 2, margin);
    cairo_line_to(cr, x0 - lw / 2, y0 + lw / 2);
    cairo_line_to(cr, x0 + pw + lw / 2, y0 + lw / 2);
    cairo_line_to(cr, x0 + pw + lw / 2, margin);
    cairo_stroke(cr);

    /* legend: colour bar, range, label */
    const double ly = y0 + margin + 0.3 * fs;
    double tx = margin;
    char text[512], label[256];
    safe_text(f->label, label, sizeof label);
    cairo_select_font_face(cr, "sans-serif", CAIRO_FONT_SLANT_NORMAL, CAIRO_FONT_WEIGHT_NORMAL);
    cairo_set_font_size(cr, fs);
    if (mode != IDM_COLOR_ID) {
        const unsigned char(*map)[3] = mode == IDM_COLOR_SPEED  ? VIRIDIS
                                       : mode == IDM_COLOR_SPIN ? BLUE_RED
                                                                : INFERNO;
        double bw = fmin(pw / 3, 12 * fs);
        cairo_pattern_t *grad = cairo_pattern_create_linear(tx, 0, tx + bw, 0);
        for (int k = 0; k <= 8; k++) {
            rgb c = colormap(map, k / 8.0);
            cairo_pattern_add_color_stop_rgb(grad, k / 8.0, c.r, c.g, c.b);
        }
        cairo_rectangle(cr, tx, ly, bw, fs);
        cairo_set_source(cr, grad);
        cairo_fill(cr);
        cairo_pattern_destroy(grad);
        tx += bw + 0.6 * fs;
        const bool fixed = f->color_hi > f->color_lo;
        const char *unit = fixed ? "N/m" : "N/m (99th pct)";
        if (mode == IDM_COLOR_SPEED)
            unit = "m/s";
        else if (mode == IDM_COLOR_SPIN)
            unit = fixed ? "rad/s (ccw +)" : "rad/s (ccw +, 99th pct)";
        snprintf(text, sizeof text, "%s %.3g to %.3g %s%s%s", idm_color_mode_name(mode), lo, hi, unit,
                 label[0] ? "   " : "", label);
    } else {
        snprintf(text, sizeof text, "colour: grain id%s%s", label[0] ? "   " : "", label);
    }
    cairo_set_source_rgb(cr, 0, 0, 0);
    cairo_move_to(cr, tx, ly + 0.85 * fs);
    cairo_show_text(cr, text);
    if (f->overlay && f->overlay[0])
        draw_overlay(cr, f->overlay, margin + 0.6 * fs, margin, 1.3 * fs);

    cairo_status_t cs = cairo_status(cr);
    cairo_destroy(cr);
    cairo_surface_flush(surf);
    if (cs == CAIRO_STATUS_SUCCESS)
        cs = cairo_surface_status(surf);
    if (cs != CAIRO_STATUS_SUCCESS) {
        cairo_surface_destroy(surf);
        return idm_fail(cs == CAIRO_STATUS_NO_MEMORY ? IDM_ERR_MEMORY : IDM_ERR_IO, "cannot render '%s': cairo: %s",
                        path, cairo_status_to_string(cs));
    }
    *out = surf;
    return IDM_OK;
}

idm_status idm_render_png(const idm_frame *f, idm_color_mode mode, int width_px, const char *path)
{
    cairo_surface_t *surf;
    idm_status st = draw(f, mode, width_px, path, NULL, &surf);
    if (st != IDM_OK)
        return st;
    char tmp[PATH_MAX + 32];
    FILE *out;
    st = idm__temp_fopen(path, "PNG", tmp, sizeof tmp, &out);
    if (st != IDM_OK) {
        cairo_surface_destroy(surf);
        return st;
    }
    png_sink sink = {out};
    cairo_status_t cs = cairo_surface_write_to_png_stream(surf, png_write, &sink);
    cairo_surface_destroy(surf);
    if (cs != CAIRO_STATUS_SUCCESS) {
        idm__temp_abandon(out, tmp);
        return idm_fail(IDM_ERR_IO, "cannot write PNG '%s': cairo: %s", path, cairo_status_to_string(cs));
    }
    return idm__temp_fclose_commit(out, tmp, path, "PNG");
}

idm_status idm_render_image(const idm_frame *f, idm_color_mode mode, int width_px, idm_image *img)
{
    cairo_surface_t *surf;
    idm_status st = draw(f, mode, width_px, "(image)", img, &surf);
    if (st != IDM_OK)
        return st;
    if (img->data) { /* drawn in place */
        cairo_surface_destroy(surf);
        return IDM_OK;
    }
    const int w = cairo_image_surface_get_width(surf), h = cairo_image_surface_get_height(surf);
    const int stride = cairo_image_surface_get_stride(surf);
    img->data = malloc((size_t)stride * (size_t)h);
    if (!img->data) {
        cairo_surface_destroy(surf);
        return idm_fail(IDM_ERR_MEMORY, "out of memory for a %d x %d picture", w, h);
    }
    memcpy(img->data, cairo_image_surface_get_data(surf), (size_t)stride * (size_t)h);
    img->width = w;
    img->height = h;
    img->stride = stride;
    cairo_surface_destroy(surf);
    return IDM_OK;
}

void idm_image_free(idm_image *img)
{
    free(img->data);
    memset(img, 0, sizeof *img);
}

idm_status idm_render_world(idm_world *w, idm_color_mode mode, int width_px, double view_height, const char *label,
                            const char *path)
{
    double *pressure = NULL;
    const int n = idm_world_get_state(w).n;
    if (mode == IDM_COLOR_PRESSURE) {
        pressure = malloc((n > 0 ? (size_t)n : 1) * sizeof *pressure);
        if (!pressure)
            return idm_fail(IDM_ERR_MEMORY, "out of memory rendering %d grains", n);
        idm_status st = idm_world_contact_pressure(w, pressure);
        if (st != IDM_OK) {
            free(pressure);
            return st;
        }
    }
    /* after the pressure pass: it may have re-sorted the grains */
    const idm_world_state ws = idm_world_get_state(w);
    idm_frame f = {.n = ws.n, .x = ws.x, .y = ws.y, .r = ws.r, .vx = ws.vx, .vy = ws.vy, .pressure = pressure,
                   .spin = ws.omega, .id = ws.id, .width = ws.width, .view_height = view_height,
                   .has_projectile = ws.proj.active, .px = ws.proj.x, .py = ws.proj.y, .pr = ws.proj.r,
                   .label = label};
    idm_status st = idm_render_png(&f, mode, width_px, path);
    free(pressure);
    return st;
}

idm_status idm_render_bed(const idm_bed *bed, idm_color_mode mode, int width_px, double view_height,
                          const char *label, const char *path)
{
    if (mode == IDM_COLOR_PRESSURE) {
        idm_params p = bed->params;
        p.integration.threads = 1;
        idm_world *w;
        idm_status st = idm_bed_to_world(bed, &p, &w);
        if (st != IDM_OK)
            return st;
        st = idm_render_world(w, mode, width_px, view_height, label, path);
        idm_world_destroy(w);
        return st;
    }
    idm_frame f = {.n = bed->n, .x = bed->x, .y = bed->y, .r = bed->r, .vx = bed->vx, .vy = bed->vy,
                   .spin = bed->omega, .id = bed->id, .width = bed->width, .view_height = view_height, .label = label};
    return idm_render_png(&f, mode, width_px, path);
}

void idm_render_release_caches(void)
{
    cairo_debug_reset_static_data();
    /* fontconfig comes with cairo but is not linked here: found at run time */
    void *sym = dlsym(RTLD_DEFAULT, "FcFini");
    if (sym) {
        void (*fc_fini)(void);
        memcpy(&fc_fini, &sym, sizeof fc_fini);
        fc_fini();
    }
}
