/* Frames files and movies: stored states read back within their stated
 * precision, damage is refused, one colour range holds in every frame, an
 * MP4 decodes (with libavformat, independently of the encoder's code) to
 * the frames and size it was given, and on a real run snapshots change no
 * bit of the trajectory while a killed and resumed run stores the same
 * frames, byte for byte, as an uninterrupted one. */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>
#include <cmocka.h>

#include <libavcodec/avcodec.h>
#include <libavformat/avformat.h>

#include "core/world_internal.h"
#include "impactdem/impact.h"
#include "impactdem/movie.h"
#include "impactdem/prepare.h"
#include "impactdem/render.h"
#include "core/world_hooks.h"
#include "io/disks.h"

#include <cairo.h>

static char root[256];

static const char *tpath(const char *name)
{
    static char buf[8][400];
    static int k;
    k = (k + 1) % 8;
    snprintf(buf[k], sizeof buf[k], "%s/%s", root, name);
    return buf[k];
}

static char *read_file(const char *path, long *size)
{
    FILE *f = fopen(path, "rb");
    if (!f)
        return NULL;
    fseek(f, 0, SEEK_END);
    *size = ftell(f);
    fseek(f, 0, SEEK_SET);
    char *buf = malloc((size_t)*size + 1);
    if (fread(buf, 1, (size_t)*size, f) != (size_t)*size) {
        free(buf);
        buf = NULL;
    }
    fclose(f);
    return buf;
}

static void write_file(const char *path, const char *data, long size)
{
    FILE *f = fopen(path, "wb");
    assert_non_null(f);
    assert_int_equal(fwrite(data, 1, (size_t)size, f), (size_t)size);
    fclose(f);
}

static double lattice_radius(uint32_t id)
{
    return 0.00102 + 2e-6 * (id % 10);
}

/* A world of 40 grains on a lattice, ids shuffled against the array
 * order, grain k moving at (k + 1) mm/s; frictional for mu > 0. */
static idm_world *lattice_world(double mu)
{
    idm_params p;
    idm_params_default(&p);
    p.integration.threads = 1;
    p.friction.mu = mu;
    idm_world *w;
    assert_int_equal(idm_world_create(&w, &p, 0.02, 0.02, 40), IDM_OK);
    for (int i = 0; i < 40; i++) {
        const uint32_t id = (uint32_t)((i * 17) % 40);
        /* neighbours in a row overlap by up to 26 um: contacts, so pressures */
        const double x = 0.0012 + 0.00205 * (i % 8) + 1e-4 * (i / 8), y = 0.0011 + 0.0021 * (i / 8);
        const double v = 1e-3 * (id + 1);
        assert_int_equal(idm_world_add_grain(w, x, y, 0.6 * v, -0.8 * v, lattice_radius(id), id), IDM_OK);
    }
    idm_world_set_projectile(w, 0.01, 0.015, 0.0, -0.5, 0.004, 2520);
    assert_int_equal(idm_world_compute_forces(w), IDM_OK);
    return w;
}

static idm_frames_info lattice_info(void)
{
    idm_frames_info info = {.n = 40, .width = 0.02, .view_height = 0.018, .projectile_radius = 0.002, .v_i = 0.5,
                            .pressure_ref = 0.1, .interval = 1e-3};
    snprintf(info.label, sizeof info.label, "lattice");
    return info;
}

static void frames_read_back_within_their_precision(void **state)
{
    (void)state;
    idm_world *w = lattice_world(0);
    const idm_frames_info info = lattice_info();
    idm_frames_writer *fw;
    assert_int_equal(idm_frames_create(tpath("a.idmf"), &info, w, &fw), IDM_OK);
    double *pressure = malloc(40 * sizeof *pressure);
    /* independent references, by id: positions, speed and pressure of each frame */
    double ref_x[3][40], ref_y[3][40], ref_s[3][40], ref_p[3][40];
    for (int k = 0; k < 3; k++) {
        for (int i = 0; i < 40; i++) /* grains move between frames (tens of quanta): stored as changes */
            w->y[i] += 3e-6 * k * (i % 3);
        idm__world_invalidate_neighbours(w);
        assert_int_equal(idm_world_compute_forces(w), IDM_OK);
        assert_int_equal(idm_world_contact_pressure(w, pressure), IDM_OK);
        for (int i = 0; i < 40; i++) {
            const uint32_t id = w->id[i];
            ref_x[k][id] = w->x[i];
            ref_y[k][id] = w->y[i];
            ref_s[k][id] = hypot(w->vx[i], w->vy[i]);
            ref_p[k][id] = pressure[i];
        }
        const idm_frame_stamp stamp = {1e-3 * k, 2e-3 * k, 0.5 - 0.1 * k};
        idm_frame f;
        assert_int_equal(idm_frames_append(fw, w, &stamp, &f), IDM_OK);
        assert_int_equal(f.n, 40);
    }
    assert_int_equal(idm_frames_written(fw), 3);
    assert_int_equal(idm_frames_close(fw), IDM_OK);

    idm_frames_reader *fr;
    assert_int_equal(idm_frames_open(tpath("a.idmf"), &fr), IDM_OK);
    assert_int_equal(idm_frames_count(fr), 3);
    assert_string_equal(idm_frames_reader_info(fr)->label, "lattice");
    const double quantum = 1.25 * 0.02 / 65534; /* docs/movie.md */
    bool pressure_seen = false;
    for (int k = 0; k < 3; k++) {
        idm_frame f;
        idm_frame_stamp s;
        assert_int_equal(idm_frames_next(fr, &f, &s), 1);
        assert_true(s.t == 1e-3 * k && s.z == 2e-3 * k && s.v == 0.5 - 0.1 * k);
        for (int id = 0; id < 40; id++) {
            assert_true(fabs(f.x[id] - ref_x[k][id]) <= 0.5 * quantum * (1 + 1e-9));
            assert_true(fabs(f.y[id] - ref_y[k][id]) <= 0.5 * quantum * (1 + 1e-9));
            assert_true(fabs(f.speed[id] - ref_s[k][id]) <= ref_s[k][id] / 256); /* 8 significant bits */
            assert_true(fabs(f.pressure[id] - ref_p[k][id]) <= ref_p[k][id] / 256);
            assert_true(fabs(f.r[id] - lattice_radius((uint32_t)id)) < 1e-10);
            pressure_seen |= ref_p[k][id] > 0;
        }
        assert_true(f.has_projectile);
        assert_true(strstr(f.overlay, "t = ") != NULL);
    }
    assert_true(pressure_seen); /* the lattice has contacts: the test of the pressure is not empty */
    idm_frame f;
    idm_frame_stamp s;
    assert_int_equal(idm_frames_next(fr, &f, &s), 0);
    idm_frames_close_reader(fr);

    /* a partial last frame (a run killed while writing) is left out ... */
    long size;
    char *bytes = read_file(tpath("a.idmf"), &size);
    write_file(tpath("cut.idmf"), bytes, size - 5);
    assert_int_equal(idm_frames_open(tpath("cut.idmf"), &fr), IDM_OK);
    assert_int_equal(idm_frames_count(fr), 2);
    idm_frames_close_reader(fr);
    /* ... and a resumed run cuts it off and goes on */
    assert_int_equal(idm_frames_resume(tpath("cut.idmf"), 2, w, &fw), IDM_OK);
    const idm_frame_stamp stamp = {2e-3, 4e-3, 0.3};
    assert_int_equal(idm_frames_append(fw, w, &stamp, NULL), IDM_OK);
    assert_int_equal(idm_frames_close(fw), IDM_OK);
    long size2;
    char *again = read_file(tpath("cut.idmf"), &size2);
    assert_int_equal(size2, size);
    assert_memory_equal(again, bytes, (size_t)size); /* the same state stores the same bytes */
    free(again);
    /* asked for more frames than it holds: refused */
    write_file(tpath("cut.idmf"), bytes, size - 5);
    assert_int_equal(idm_frames_resume(tpath("cut.idmf"), 3, w, &fw), IDM_ERR_FORMAT);
    assert_null(fw);

    /* a flipped bit in the last frame: refused when that frame is read */
    bytes[size - 20] ^= 0x10;
    write_file(tpath("bad.idmf"), bytes, size);
    assert_int_equal(idm_frames_open(tpath("bad.idmf"), &fr), IDM_OK);
    assert_int_equal(idm_frames_next(fr, &f, &s), 1);
    assert_int_equal(idm_frames_next(fr, &f, &s), 1);
    assert_int_equal(idm_frames_next(fr, &f, &s), -1);
    assert_non_null(strstr(idm_last_error(), "checksum"));
    idm_frames_close_reader(fr);
    /* in the header: refused at once */
    bytes[size - 20] ^= 0x10;
    bytes[30] ^= 0x01;
    write_file(tpath("bad.idmf"), bytes, size);
    assert_int_equal(idm_frames_open(tpath("bad.idmf"), &fr), IDM_ERR_FORMAT);
    assert_null(fr);
    write_file(tpath("bad.idmf"), "IMPACTDEM-BED\n", 14);
    assert_int_equal(idm_frames_open(tpath("bad.idmf"), &fr), IDM_ERR_FORMAT);
    free(bytes);
    free(pressure);
    idm_world_destroy(w);
}

/* The pixel at the centre of grain `id` of a picture of `f`. */
static uint32_t grain_pixel(const idm_frame *f, const idm_image *img, int id)
{
    const double margin = fmax(4.0, floor(img->width / 100.0)), scale = (img->width - 2 * margin) / f->width;
    const double ph = ceil(f->view_height * scale);
    const int px = (int)(margin + f->x[id] * scale), py = (int)(margin + ph - f->y[id] * scale);
    uint32_t v;
    memcpy(&v, img->data + (size_t)py * img->stride + 4 * (size_t)px, sizeof v);
    return v & 0xffffffu;
}

/* A white canvas of w x h pixels in a cairo image. */
static cairo_surface_t *white(int w, int h)
{
    cairo_surface_t *s = cairo_image_surface_create(CAIRO_FORMAT_RGB24, w, h);
    cairo_t *cr = cairo_create(s);
    cairo_set_source_rgb(cr, 1, 1, 1);
    cairo_paint(cr);
    cairo_destroy(cr);
    cairo_surface_flush(s);
    return s;
}

static void disks_cover_their_area_and_match_cairo(void **state)
{
    (void)state;
    enum { W = 96, H = 64 };
    const double cx[4] = {10.3, 30.71, 55.5, 80.2}, cy[4] = {12.6, 30.05, 31.33, 40.9}, r[4] = {0.9, 2.6, 6.3, 15.2};
    const uint32_t rgb = 0x3b528b; /* viridis at 1/4 */
    /* the area: a black disk on white darkens pi r^2 pixels' worth */
    for (int k = 0; k < 4; k++) {
        cairo_surface_t *s = white(W, H);
        idm__canvas c = {cairo_image_surface_get_data(s), cairo_image_surface_get_stride(s), 0, 0, W, H};
        idm__draw_disk(&c, cx[k], cy[k], r[k], 0x000000, false);
        double covered = 0;
        for (int y = 0; y < H; y++)
            for (int x = 0; x < W; x++) {
                uint32_t v;
                memcpy(&v, c.data + (size_t)y * c.stride + 4 * (size_t)x, 4);
                covered += (255 - (double)(v & 0xff)) / 255;
            }
        const double area = M_PI * r[k] * r[k];
        if (fabs(covered - area) > 0.01 * area + 0.05)
            fail_msg("radius %g px: covers %.4f px^2, pi r^2 = %.4f", r[k], covered, area);
        cairo_surface_destroy(s);
    }
    /* against cairo's own disks and outlines (as render.c drew them before) */
    cairo_surface_t *mine = white(W, H), *ref = white(W, H);
    idm__canvas c = {cairo_image_surface_get_data(mine), cairo_image_surface_get_stride(mine), 0, 0, W, H};
    cairo_t *cr = cairo_create(ref);
    for (int k = 0; k < 4; k++) {
        const bool outline = r[k] >= 3.0;
        idm__draw_disk(&c, cx[k], cy[k], r[k], rgb, outline);
        if (outline) {
            cairo_set_source_rgba(cr, 0, 0, 0, 0.35);
            cairo_arc(cr, cx[k], cy[k], r[k] + 0.3, 0, 2 * M_PI);
            cairo_fill(cr);
        }
        cairo_set_source_rgb(cr, 0x3b / 255.0, 0x52 / 255.0, 0x8b / 255.0);
        cairo_arc(cr, cx[k], cy[k], outline ? r[k] - 0.3 : r[k], 0, 2 * M_PI);
        cairo_fill(cr);
    }
    cairo_destroy(cr);
    cairo_surface_flush(ref);
    const unsigned char *a = cairo_image_surface_get_data(mine), *b = cairo_image_surface_get_data(ref);
    const int stride = cairo_image_surface_get_stride(ref);
    double sum = 0;
    int worst = 0, edge = 0;
    for (int y = 0; y < H; y++)
        for (int x = 0; x < W; x++)
            for (int ch = 0; ch < 3; ch++) {
                const int d = abs(a[y * stride + 4 * x + ch] - b[y * stride + 4 * x + ch]);
                sum += d;
                worst = d > worst ? d : worst;
                edge += d > 2;
            }
    print_message("disks against cairo: mean %.3f, largest %d, %d channel values off by more than 2\n",
                  sum / (3.0 * W * H), worst, edge);
    assert_true(sum / (3.0 * W * H) < 0.3); /* edges only: 0.3 of 255 over the whole canvas */
    assert_true(worst <= 24);               /* an edge pixel's coverage off by under a tenth */
    cairo_surface_destroy(mine);
    cairo_surface_destroy(ref);
}

static void one_color_range_in_every_frame(void **state)
{
    (void)state;
    /* two frames: grain 0 at 0.2 m/s in both; the fastest other grain at
     * 0.4 m/s in the first, 2 m/s in the second */
    double x[3] = {0.004, 0.010, 0.016}, y[3] = {0.004, 0.004, 0.004}, r[3] = {0.0015, 0.0015, 0.0015};
    double s1[3] = {0.2, 0.4, 0.1}, s2[3] = {0.2, 2.0, 0.1};
    idm_frame a = {.n = 3, .x = x, .y = y, .r = r, .speed = s1, .width = 0.02, .view_height = 0.01};
    idm_frame b = a;
    b.speed = s2;
    double lo1, hi1, lo2, hi2;
    /* a frame's own range follows its maximum: the flicker of issue 33 */
    assert_int_equal(idm_render_color_range(&a, IDM_COLOR_SPEED, &lo1, &hi1), IDM_OK);
    assert_int_equal(idm_render_color_range(&b, IDM_COLOR_SPEED, &lo2, &hi2), IDM_OK);
    assert_true(hi1 == 0.4 && hi2 == 2.0);
    idm_image ia = {0}, ib = {0};
    assert_int_equal(idm_render_image(&a, IDM_COLOR_SPEED, 200, &ia), IDM_OK);
    assert_int_equal(idm_render_image(&b, IDM_COLOR_SPEED, 200, &ib), IDM_OK);
    assert_true(grain_pixel(&a, &ia, 0) != grain_pixel(&b, &ib, 0));
    idm_image_free(&ia);
    idm_image_free(&ib);
    /* one range for both: the same speed is the same colour */
    a.color_lo = b.color_lo = 0.0;
    a.color_hi = b.color_hi = 1.0;
    assert_int_equal(idm_render_color_range(&a, IDM_COLOR_SPEED, &lo1, &hi1), IDM_OK);
    assert_int_equal(idm_render_color_range(&b, IDM_COLOR_SPEED, &lo2, &hi2), IDM_OK);
    assert_true(lo1 == 0 && hi1 == 1 && lo2 == 0 && hi2 == 1);
    assert_int_equal(idm_render_image(&a, IDM_COLOR_SPEED, 200, &ia), IDM_OK);
    assert_int_equal(idm_render_image(&b, IDM_COLOR_SPEED, 200, &ib), IDM_OK);
    assert_int_equal(grain_pixel(&a, &ia, 0), grain_pixel(&b, &ib, 0));
    assert_int_equal(grain_pixel(&a, &ia, 2), grain_pixel(&b, &ib, 2));
    /* 0.2 of the range of viridis: between its samples at 1/8 (71,45,123)
     * and 2/8 (59,82,139), at 0.6 of the way */
    const uint32_t c = grain_pixel(&a, &ia, 0);
    const int red = (int)(c >> 16), green = (int)(c >> 8 & 0xff), blue = (int)(c & 0xff);
    assert_true(abs(red - 64) <= 1 && abs(green - 67) <= 1 && abs(blue - 133) <= 1);
    /* drawn again in place, over the same pixels: the same picture */
    idm_image again = {.width = ia.width, .height = ia.height, .stride = ia.stride,
                       .data = malloc((size_t)ia.stride * ia.height)};
    assert_int_equal(idm_render_image(&a, IDM_COLOR_SPEED, 200, &again), IDM_OK);
    assert_memory_equal(again.data, ia.data, (size_t)ia.stride * ia.height);
    idm_image_free(&again);
    idm_image_free(&ia);
    idm_image_free(&ib);
    /* the movie's default range: speed 0 to v_i, pressure 0 to pressure_ref */
    const idm_frames_info info = lattice_info();
    idm_movie_options o = {0};
    idm_movie_color_range(&o, &info, &lo1, &hi1);
    assert_true(lo1 == 0 && hi1 == 0.5);
    o.color = IDM_COLOR_PRESSURE;
    idm_movie_color_range(&o, &info, &lo1, &hi1);
    assert_true(lo1 == 0 && hi1 == 0.2); /* twice p_floor */
    o.color_lo = 0.25;
    o.color_hi = 3;
    idm_movie_color_range(&o, &info, &lo1, &hi1);
    assert_true(lo1 == 0.25 && hi1 == 3);
}

/* A frictional run's frames hold each grain's spin (format version 2),
 * read back to bfloat16's 8 bits; a frictionless run's stay version 1, with
 * no spin, and colour by spin is refused there. In a picture by spin a
 * grain turning counterclockwise is red, clockwise blue, still white. */
static void spins_are_stored_and_drawn(void **state)
{
    (void)state;
    idm_world *w = lattice_world(0.3);
    double rsum = 0;
    for (int id = 0; id < 40; id++)
        rsum += (float)lattice_radius((uint32_t)id);
    for (int i = 0; i < 40; i++) /* by id: -74 to +70.3 rad/s, 0 at id 20 */
        assert_int_equal(idm_world_set_grain_spin(w, i, 0, 3.7 * ((double)w->id[i] - 20)), IDM_OK);
    assert_int_equal(idm_world_compute_forces(w), IDM_OK);
    double ref[40];
    for (int i = 0; i < 40; i++)
        ref[w->id[i]] = w->omega[i];
    const idm_frames_info info = lattice_info();
    idm_frames_writer *fw;
    assert_int_equal(idm_frames_create(tpath("spin.idmf"), &info, w, &fw), IDM_OK);
    assert_true(idm_frames_writer_info(fw)->spins);
    const idm_frame_stamp stamp = {0, 0, 0.5};
    assert_int_equal(idm_frames_append(fw, w, &stamp, NULL), IDM_OK);
    assert_int_equal(idm_frames_close(fw), IDM_OK);
    long size;
    char *bytes = read_file(tpath("spin.idmf"), &size);
    assert_int_equal(bytes[16], 2); /* the format version, little-endian */
    free(bytes);
    idm_frames_reader *fr;
    assert_int_equal(idm_frames_open(tpath("spin.idmf"), &fr), IDM_OK);
    const idm_frames_info ri = *idm_frames_reader_info(fr);
    assert_true(ri.spins);
    assert_true(fabs(ri.grain_radius - rsum / 40) < 1e-12);
    idm_frame f;
    idm_frame_stamp s;
    assert_int_equal(idm_frames_next(fr, &f, &s), 1);
    assert_non_null(f.spin);
    for (int id = 0; id < 40; id++)
        assert_true(fabs(f.spin[id] - ref[id]) <= fabs(ref[id]) / 256);
    /* the frame's own range, symmetric: the 99th percentile of |w|, entry
     * floor(0.99 x 39) = 38 of the 40 sorted, 70.3 (ids 1 and 39; id 0's
     * 74 lies above it) */
    double lo, hi;
    assert_int_equal(idm_render_color_range(&f, IDM_COLOR_SPIN, &lo, &hi), IDM_OK);
    assert_true(hi == -f.spin[1] && hi == f.spin[39] && lo == -hi);
    idm_image img = {0};
    assert_int_equal(idm_render_image(&f, IDM_COLOR_SPIN, 400, &img), IDM_OK);
    const uint32_t ccw = grain_pixel(&f, &img, 39), cw = grain_pixel(&f, &img, 1), still = grain_pixel(&f, &img, 20);
    assert_true((ccw >> 16) > (ccw & 0xff) + 100);              /* red */
    assert_true((cw & 0xff) > (cw >> 16) + 100);                /* blue */
    assert_true((still >> 16) > 240 && (still & 0xff) > 240);   /* white */
    idm_image_free(&img);
    idm_frames_close_reader(fr);
    /* the movie's default range: a rim at +-v_i */
    idm_movie_options o = {.color = IDM_COLOR_SPIN};
    idm_movie_color_range(&o, &ri, &lo, &hi);
    assert_true(fabs(hi - 0.5 / (rsum / 40)) < 1e-9 * hi && lo == -hi);
    /* a frictionless world's frames: version 1, no spin, refused by spin,
     * and neither run's frames can be continued by the other */
    idm_world *plain = lattice_world(0);
    assert_int_equal(idm_frames_create(tpath("plain.idmf"), &info, plain, &fw), IDM_OK);
    assert_false(idm_frames_writer_info(fw)->spins);
    assert_int_equal(idm_frames_append(fw, plain, &stamp, NULL), IDM_OK);
    assert_int_equal(idm_frames_close(fw), IDM_OK);
    bytes = read_file(tpath("plain.idmf"), &size);
    assert_int_equal(bytes[16], 1);
    free(bytes);
    assert_int_equal(idm_frames_open(tpath("plain.idmf"), &fr), IDM_OK);
    assert_false(idm_frames_reader_info(fr)->spins);
    assert_int_equal(idm_frames_next(fr, &f, &s), 1);
    assert_null(f.spin);
    assert_int_equal(idm_render_image(&f, IDM_COLOR_SPIN, 400, &img), IDM_ERR_ARGUMENT);
    assert_non_null(strstr(idm_last_error(), "frictional"));
    idm_frames_close_reader(fr);
    assert_int_equal(idm_movie_from_frames(tpath("plain.idmf"), tpath("plain.mp4"), &o, false, NULL),
                     IDM_ERR_ARGUMENT);
    assert_int_equal(idm_frames_resume(tpath("plain.idmf"), 1, w, &fw), IDM_ERR_FORMAT);
    assert_int_equal(idm_frames_resume(tpath("spin.idmf"), 1, plain, &fw), IDM_ERR_FORMAT);
    idm_world_destroy(plain);
    idm_world_destroy(w);
}

typedef struct decoded_movie {
    int frames, width, height, format;
    enum AVCodecID codec;
} decoded_movie;

/* Decode every frame of an MP4 with libavformat and libavcodec. */
static void decode_movie(const char *path, decoded_movie *d)
{
    memset(d, 0, sizeof *d);
    AVFormatContext *fc = NULL;
    assert_int_equal(avformat_open_input(&fc, path, NULL, NULL), 0);
    assert_true(avformat_find_stream_info(fc, NULL) >= 0);
    int s = av_find_best_stream(fc, AVMEDIA_TYPE_VIDEO, -1, -1, NULL, 0);
    assert_true(s >= 0);
    const AVCodec *codec = avcodec_find_decoder(fc->streams[s]->codecpar->codec_id);
    assert_non_null(codec);
    AVCodecContext *cc = avcodec_alloc_context3(codec);
    assert_int_equal(avcodec_parameters_to_context(cc, fc->streams[s]->codecpar), 0);
    assert_int_equal(avcodec_open2(cc, codec, NULL), 0);
    d->codec = cc->codec_id;
    AVPacket *pkt = av_packet_alloc();
    AVFrame *frame = av_frame_alloc();
    bool flushing = false;
    for (;;) {
        if (!flushing) {
            if (av_read_frame(fc, pkt) < 0) {
                flushing = true;
                avcodec_send_packet(cc, NULL);
            } else {
                if (pkt->stream_index == s)
                    assert_int_equal(avcodec_send_packet(cc, pkt), 0);
                av_packet_unref(pkt);
            }
        }
        int err;
        while ((err = avcodec_receive_frame(cc, frame)) == 0) {
            d->frames++;
            d->width = frame->width;
            d->height = frame->height;
            d->format = frame->format;
        }
        if (err == AVERROR_EOF)
            break;
        assert_int_equal(err, AVERROR(EAGAIN));
    }
    av_frame_free(&frame);
    av_packet_free(&pkt);
    avcodec_free_context(&cc);
    avformat_close_input(&fc);
}

static void movie_decodes_to_its_frames(void **state)
{
    (void)state;
    idm_movie_codec_messages(false);
    double x[3] = {0.004, 0.010, 0.016}, y[3] = {0.004, 0.004, 0.004}, r[3] = {0.0015, 0.0015, 0.0015};
    double speed[3] = {0.2, 0.4, 0.1};
    char overlay[64];
    idm_frame f = {.n = 3, .x = x, .y = y, .r = r, .speed = speed, .width = 0.02, .view_height = 0.0101,
                   .label = "three grains", .overlay = overlay, .has_projectile = 1, .px = 0.01, .pr = 0.002};
    idm_movie_options o = {.width_px = 320, .fps = 10};
    idm_movie *m;
    assert_int_equal(idm_movie_open(tpath("m.mp4"), &o, 0.0, 1.0, &m), IDM_OK);
    idm_image probe = {0}; /* the size of each picture, drawn independently */
    assert_int_equal(idm_render_image(&f, IDM_COLOR_SPEED, 320, &probe), IDM_OK);
    for (int k = 0; k < 12; k++) {
        f.py = 0.012 - 0.0005 * k;
        snprintf(overlay, sizeof overlay, "t = %d ms", k);
        assert_int_equal(idm_movie_add(m, &f), IDM_OK);
    }
    struct stat sb;
    assert_int_not_equal(stat(tpath("m.mp4"), &sb), 0); /* not before it is finished */
    idm_movie_stats ms;
    assert_int_equal(idm_movie_finish(m, &ms), IDM_OK);
    assert_int_equal(ms.frames, 12);
    assert_int_equal(ms.width, 320);
    assert_int_equal(ms.height, (probe.height + 1) & ~1);
    assert_int_equal(stat(tpath("m.mp4"), &sb), 0);
    assert_int_equal(ms.bytes, sb.st_size);
    decoded_movie d;
    decode_movie(tpath("m.mp4"), &d);
    assert_int_equal(d.codec, AV_CODEC_ID_H264);
    assert_int_equal(d.frames, 12);
    assert_int_equal(d.width, 320);
    assert_int_equal(d.height, (probe.height + 1) & ~1);
    assert_int_equal(d.height % 2, 0);
    assert_int_equal(d.format, AV_PIX_FMT_YUV420P);
    idm_image_free(&probe);

    /* refusals, nothing left behind */
    o.width_px = 321;
    assert_int_equal(idm_movie_open(tpath("odd.mp4"), &o, 0.0, 1.0, &m), IDM_ERR_ARGUMENT);
    o.width_px = 320;
    assert_int_equal(idm_movie_open(tpath("empty.mp4"), &o, 1.0, 1.0, &m), IDM_ERR_ARGUMENT);
    assert_int_equal(idm_movie_open(tpath("none.mp4"), &o, 0.0, 1.0, &m), IDM_OK);
    assert_int_equal(idm_movie_finish(m, NULL), IDM_ERR_ARGUMENT); /* no frames */
    assert_int_equal(idm_movie_open(tpath("other.mp4"), &o, 0.0, 1.0, &m), IDM_OK);
    assert_int_equal(idm_movie_add(m, &f), IDM_OK);
    f.view_height = 0.02; /* a taller picture mid-movie */
    assert_int_equal(idm_movie_add(m, &f), IDM_ERR_ARGUMENT);
    idm_movie_abandon(m);
    assert_int_not_equal(stat(tpath("none.mp4"), &sb), 0);
    assert_int_not_equal(stat(tpath("other.mp4"), &sb), 0);
    char cmd[400];
    snprintf(cmd, sizeof cmd, "ls %s | grep -q tmp", root);
    assert_int_not_equal(system(cmd), 0); /* no temporary file left */
}

static void run_movie_and_resume(void **state)
{
    (void)state;
    idm_params p;
    idm_params_default(&p);
    p.integration.threads = 1;
    p.bed.seed = 5;
    idm_bed bed;
    assert_int_equal(idm_bed_prepare(&p, 0.02, 150, &bed, NULL, NULL), IDM_OK);
    p.impact.diameter = 3e-3;
    p.impact.density_ratio = 1.0;
    p.impact.impact_speed = 0.4;
    p.impact.max_time = 0.006;
    p.impact.stop_hold = 0.003;
    p.impact.checkpoint_minutes = 0;
    idm_impact_result plain, snap, resumed;
    idm_impact_options o = {.out_dir = tpath("plain"), .quiet = true};
    assert_int_equal(idm_impact_run(&p, &bed, &o, &plain), IDM_OK);
    assert_int_equal(plain.frames, 0);
    p.impact.snapshot_interval = 5e-4;
    idm_movie_options view = {.width_px = 240, .fps = 10};
    o = (idm_impact_options){.out_dir = tpath("snap"), .quiet = true, .movie = true, .png = true, .view = &view};
    assert_int_equal(idm_impact_run(&p, &bed, &o, &snap), IDM_OK);
    /* snapshots change no bit of the run */
    long sa, sb;
    char *a = read_file(tpath("plain/series.csv"), &sa), *b = read_file(tpath("snap/series.csv"), &sb);
    assert_int_equal(sa, sb);
    assert_memory_equal(a, b, (size_t)sa);
    free(a);
    free(b);
    /* a frame every 0.5 ms from t = 0 to t_end */
    const int64_t frames = (int64_t)floor(snap.t_end / 5e-4 + 1e-9) + 1;
    assert_int_equal(snap.frames, frames);
    assert_int_equal(snap.movie.frames, frames);
    decoded_movie d;
    decode_movie(tpath("snap/movie.mp4"), &d);
    assert_int_equal(d.frames, frames);
    assert_int_equal(d.width, 240);
    struct stat st;
    char png[64];
    snprintf(png, sizeof png, "snap/frames/frame_%05lld.png", (long long)(frames - 1));
    assert_int_equal(stat(tpath(png), &st), 0);

    /* killed twice and resumed: the same frames, byte for byte, and a whole movie */
    o.out_dir = tpath("killed");
    o.stop_at_step = 20000;
    assert_int_equal(idm_impact_run(&p, &bed, &o, &resumed), IDM_ERR_INTERRUPTED);
    assert_int_not_equal(stat(tpath("killed/movie.mp4"), &st), 0); /* no half movie */
    o.resume = true;
    o.stop_at_step = 45001;
    assert_int_equal(idm_impact_run(&p, &bed, &o, &resumed), IDM_ERR_INTERRUPTED);
    o.stop_at_step = 0;
    assert_int_equal(idm_impact_run(&p, &bed, &o, &resumed), IDM_OK);
    a = read_file(tpath("snap/frames/frames.idmf"), &sa);
    b = read_file(tpath("killed/frames/frames.idmf"), &sb);
    assert_non_null(a);
    assert_int_equal(sa, sb);
    assert_memory_equal(a, b, (size_t)sa);
    free(a);
    free(b);
    assert_int_equal(resumed.movie.frames, frames);
    decode_movie(tpath("killed/movie.mp4"), &d);
    assert_int_equal(d.frames, frames);

    /* the finished run's movie: its frames, scanned range within the stored speeds */
    idm_movie_stats ms;
    idm_movie_options post = {.color = IDM_COLOR_PRESSURE, .width_px = 240};
    assert_int_equal(idm_movie_from_frames(tpath("snap/frames/frames.idmf"), tpath("post.mp4"), &post, true, &ms),
                     IDM_OK);
    assert_int_equal(ms.frames, frames);
    assert_true(ms.color_lo == 0 && ms.color_hi > 0);
    decode_movie(tpath("post.mp4"), &d);
    assert_int_equal(d.frames, frames);
    idm_bed_free(&bed);
}

static int setup(void **state)
{
    (void)state;
    snprintf(root, sizeof root, "/tmp/idm_test_movie_%d", (int)getpid());
    return mkdir(root, 0777);
}

static int teardown(void **state)
{
    (void)state;
    idm_render_release_caches(); /* for LeakSanitizer */
    if (getenv("IDM_KEEP_TEST_FILES"))
        return 0;
    char cmd[300];
    snprintf(cmd, sizeof cmd, "rm -rf %s", root);
    return system(cmd) == 0 ? 0 : -1;
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(frames_read_back_within_their_precision),
        cmocka_unit_test(disks_cover_their_area_and_match_cairo),
        cmocka_unit_test(one_color_range_in_every_frame),
        cmocka_unit_test(spins_are_stored_and_drawn),
        cmocka_unit_test(movie_decodes_to_its_frames),
        cmocka_unit_test(run_movie_and_resume),
    };
    return cmocka_run_group_tests(tests, setup, teardown);
}
