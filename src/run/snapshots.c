/* Snapshots of an impact run (snapshots.h): every snapshot is stored in
 * frames/frames.idmf first, and the PNG frame and the movie frame are drawn
 * from the stored state, so that `impactdem movie RUN` on the finished run
 * draws the same pictures. The view (the box up to two projectile
 * diameters above the surface) and the colour range are fixed for the run:
 * frames do not flicker. */
#include "run/snapshots.h"

#include <limits.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

#include "core/fail.h"
#include "impactdem/movie.h"
#include "impactdem/render.h"

struct idm__snapshots {
    char frames_dir[PATH_MAX];
    idm_frames_writer *fw;
    idm_movie *movie;
    idm_movie_options view;
    double lo, hi;             /* colour range of PNG frames and the movie */
    bool png;
};

/* The hydrostatic pressure at the floor, the largest a bed at rest holds:
 * the weight per unit length of the packing above a unit width, phi rho_2D
 * g H, with rho_2D the mass per unit area of a grain of diameter d_g and H
 * the bed's depth (its surface). The pressure proxy of idm_world_contact_
 * pressure is of that size at the floor of a settled bed (docs/movie.md). */
static double pressure_ref(const idm_params *p, const idm_bed *bed)
{
    const double dg = p->material.grain_diameter;
    const double rho_2d = idm_params_grain_mass(p, dg) / (M_PI * 0.25 * dg * dg);
    const double phi = isfinite(bed->props.packing_fraction) && bed->props.packing_fraction > 0
                           ? bed->props.packing_fraction
                           : 0.8;
    return phi * rho_2d * p->integration.gravity * bed->props.surface_y;
}

static void frames_info(const idm_params *p, const idm_bed *bed, idm_frames_info *info)
{
    memset(info, 0, sizeof *info);
    const double d = p->impact.diameter;
    info->n = bed->n;
    info->width = bed->width;
    info->view_height = fmin(bed->box_height > 0 ? bed->box_height : INFINITY, bed->props.surface_y + 2.0 * d);
    if (!(info->view_height > 0))
        info->view_height = bed->width;
    info->projectile_radius = 0.5 * d;
    info->v_i = p->impact.impact_speed;
    info->pressure_ref = pressure_ref(p, bed);
    info->interval = p->impact.snapshot_interval;
    snprintf(info->label, sizeof info->label, "d = %.3g mm, rho = %.3g rho_g, v_i = %.3g m/s, %d grains", 1e3 * d,
             p->impact.density_ratio, p->impact.impact_speed, bed->n);
}

idm_status idm__snapshots_open(const idm_params *p, const idm_bed *bed, const idm__snapshot_options *o,
                               const idm_world *w, int64_t frames, idm__snapshots **out)
{
    *out = NULL;
    idm__snapshots *s = calloc(1, sizeof *s);
    if (!s)
        return idm_fail(IDM_ERR_MEMORY, "out of memory for the snapshots");
    snprintf(s->frames_dir, sizeof s->frames_dir, "%s/frames", o->out_dir);
    if (o->view)
        s->view = *o->view;
    s->png = o->png;
    if (s->view.width_px == 0)
        s->view.width_px = 960;
    if (o->movie && s->view.threads == 0)
        s->view.threads = 1; /* no encoder threads beside the simulation's */
    idm_frames_info info;
    frames_info(p, bed, &info);
    char path[PATH_MAX + 32];
    snprintf(path, sizeof path, "%s/%s", s->frames_dir, IDM_FRAMES_FILE);
    idm_status st = o->resume ? idm_frames_resume(path, frames, w, &s->fw) : idm_frames_create(path, &info, w, &s->fw);
    if (st == IDM_OK && s->view.color == IDM_COLOR_SPIN && !idm_frames_writer_info(s->fw)->spins)
        st = idm_fail(IDM_ERR_ARGUMENT, "colour by spin: the grains of a frictionless run do not turn");
    if (st == IDM_OK) /* the frames' own info: the grains' radius, whether they turn */
        idm_movie_color_range(&s->view, idm_frames_writer_info(s->fw), &s->lo, &s->hi);
    if (st == IDM_OK && o->movie) {
        char mp4[PATH_MAX + 32];
        snprintf(mp4, sizeof mp4, "%s/%s", o->out_dir, IDM_MOVIE_FILE);
        st = idm_movie_open(mp4, &s->view, s->lo, s->hi, &s->movie);
    }
    if (st == IDM_OK && o->movie && o->resume && frames > 0) {
        /* the frames before the checkpoint, into the new movie */
        idm_frames_reader *fr = NULL;
        st = idm_frames_open(path, &fr);
        idm_frame f;
        idm_frame_stamp stamp;
        for (int64_t k = 0; st == IDM_OK && k < frames; k++) {
            int got = idm_frames_next(fr, &f, &stamp);
            st = got == 1 ? idm_movie_add(s->movie, &f) : IDM_ERR_FORMAT;
        }
        idm_frames_close_reader(fr);
    }
    if (st != IDM_OK) {
        idm__snapshots_close(s, false, NULL);
        return st;
    }
    *out = s;
    return IDM_OK;
}

idm_status idm__snapshots_take(idm__snapshots *s, idm_world *w, double t, double z, double v)
{
    const idm_frame_stamp stamp = {t, z, v};
    const int64_t index = idm_frames_written(s->fw);
    idm_frame f;
    idm_status st = idm_frames_append(s->fw, w, &stamp, &f);
    if (st != IDM_OK)
        return st;
    if (s->png) {
        char path[PATH_MAX + 64];
        snprintf(path, sizeof path, "%s/frame_%05lld.png", s->frames_dir, (long long)index);
        idm_frame g = f;
        g.color_lo = s->lo;
        g.color_hi = s->hi;
        st = idm_render_png(&g, s->view.color, s->view.width_px, path);
        if (st != IDM_OK)
            return st;
    }
    return s->movie ? idm_movie_add(s->movie, &f) : IDM_OK;
}

idm_status idm__snapshots_close(idm__snapshots *s, bool finished, idm_movie_stats *stats)
{
    if (!s)
        return IDM_OK;
    idm_status st = idm_frames_close(s->fw);
    if (s->movie) {
        if (finished && st == IDM_OK)
            st = idm_movie_finish(s->movie, stats);
        else
            idm_movie_abandon(s->movie);
    }
    free(s);
    return st;
}
