/* One item of a sweep (sweep_exec.h): a bed checked or prepared, a run
 * made, resumed or recorded as failed. */
#include "run/sweep_exec.h"

#include <cJSON.h>
#include <errno.h>
#include <fcntl.h>
#include <math.h>
#include <signal.h> /* kill(pid, 0) only: whether a lock's or a claim's process still lives */
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <sys/types.h>
#include <time.h>
#include <unistd.h>

#include "core/fail.h"
#include "impactdem/bed.h"
#include "impactdem/impact.h"
#include "impactdem/prepare.h"
#include "impactdem/version.h"
#include "io/io_internal.h"
#include "run/run_folder.h"
#include "run/sweep_internal.h"
#include "util/clock.h"

static void bed_params(const exec_ctx *c, const idm_sweep_bed *b, idm_params *p)
{
    *p = c->plan->params;
    idm__sweep_bed_friction(c->plan, (int)(b - c->plan->beds), p);
    p->bed.width = b->width;
    p->bed.height = b->height;
    p->bed.grains = b->grains;
    p->bed.seed = b->seed;
    if (c->threads > 0)
        p->integration.threads = c->threads;
}

static void write_text_atomic(const char *path, const char *text)
{
    char tmp[4200];
    FILE *f;
    if (idm__temp_fopen(path, "note", tmp, sizeof tmp, &f) != IDM_OK)
        return;
    fputs(text, f);
    idm__temp_fclose_commit(f, tmp, path, "note");
}

/* A bed's preparation in one process: a line every --progress-every
 * seconds (a big bed takes tens of minutes, with no run to report on). */
typedef struct bed_progress {
    const exec_ctx *c;
    const idm_sweep_bed *b;
    double last_print;
    bool print;           /* one process alone: the lines are its own */
} bed_progress;

/* A stop request stops a bed's preparation as it stops a run: at its
 * checkpoint, from which the next invocation goes on. */
static bool prepare_go_on(void *user, const idm_prepare_progress *progress)
{
    bed_progress *bp = user;
    const double now = idm_clock_seconds();
    if (bp->print && progress && now - bp->last_print >= idm__sweep_progress_interval(bp->c)) {
        bp->last_print = now;
        idm__sweep_logf(bp->c, "bed %s: %s, %.3g s simulated in %.3g of the %.3g steps the plan expects, fastest grain %.3g m/s",
              bp->b->tag, progress->stage, progress->sim_time, (double)progress->steps,
              bp->b->grains > 0 ? bp->b->cost / bp->b->grains : NAN, progress->max_speed);
    }
    return !idm__sweep_stop_now(bp->c);
}

/* Prepare (or check) bed i; the outcome goes to c->bed_state[i]. Returns
 * false when a stop request stopped the preparation (bed_state stays
 * unknown). A bed the plan names is only checked, never prepared. */
bool idm__sweep_do_bed(exec_ctx *c, int i)
{
    const idm_sweep_bed *b = &c->plan->beds[i];
    char name[96], path[4096], failed[4096], checkpoint[4096];
    snprintf(name, sizeof name, "bed-%s", b->tag);
    idm__sweep_bed_path(c->plan, i, c->dir, path, sizeof path);
    idm__sweep_path(failed, sizeof failed, c, "beds", name, ".failed");
    idm__sweep_path(checkpoint, sizeof checkpoint, c, "beds", name, IDM_SWEEP_BED_CHECKPOINT_SUFFIX);
    if (idm__sweep_exists(path) || b->file) {
        idm_bed bed;
        char why[1200] = "";
        if (idm_bed_load(&bed, path) != IDM_OK) {
            snprintf(why, sizeof why, "%s", idm_last_error());
        } else {
            idm__sweep_bed_refused(c->plan, i, &bed, why, sizeof why);
            idm_bed_free(&bed);
        }
        if (why[0]) {
            char text[6000];
            snprintf(text, sizeof text, b->file ? "the plan's bed file %s cannot be used: %s\n"
                                                : "bed file %s exists but cannot be used: %s; remove it to prepare it again\n",
                     path, why);
            write_text_atomic(failed, text);
            idm__sweep_logf(c, "bed %s: %s", b->tag, why);
            c->bed_state[i] = 3;
        } else {
            remove(failed);
            remove(checkpoint); /* one a kill left after the bed was written */
            c->bed_state[i] = 1;
        }
        return true;
    }
    remove(failed);
    idm_params p;
    bed_params(c, b, &p);
    idm__sweep_logf(c, "bed %s: %s %d grains in %.4g x %.4g mm", b->tag, idm__sweep_exists(checkpoint) ? "resuming the preparation of" : "preparing",
          b->grains, 1e3 * b->width, 1e3 * b->height);
    double t0 = idm_clock_seconds();
    idm_bed bed;
    bed_progress bp = {c, b, t0, c->size == 1 && c->parallel <= 1};
    idm_status st = idm_bed_prepare_resumable(&p, b->width, b->grains, checkpoint, &bed, prepare_go_on, &bp);
    if (st == IDM_ERR_INTERRUPTED) {
        idm__sweep_logf(c, "bed %s: preparation stopped by a signal after %.1f s: %s", b->tag, idm_clock_seconds() - t0,
              idm_last_error());
        return false;
    }
    if (st == IDM_OK) {
        st = idm_bed_save(&bed, path);
        idm_bed_free(&bed);
        if (st == IDM_OK)
            remove(checkpoint); /* only once the bed is safely on disk */
    }
    if (st != IDM_OK) {
        char text[6000];
        char why[1024];
        snprintf(why, sizeof why, "%s", idm_last_error()); /* writing the note may fail and overwrite it */
        snprintf(text, sizeof text, "preparation of %s failed: %s: %s\n", path, idm_status_name(st), why);
        write_text_atomic(failed, text);
        idm__sweep_logf(c, "bed %s: FAILED: %s", b->tag, why);
        c->bed_state[i] = 3;
        return true;
    }
    idm__sweep_logf(c, "bed %s: prepared in %.1f s", b->tag, idm_clock_seconds() - t0);
    c->bed_state[i] = 2;
    return true;
}

void idm__sweep_write_run_failure(const exec_ctx *c, int k, const char *bed_path, idm_status st, const char *reason)
{
    const idm_sweep_run *r = &c->plan->runs[k];
    char p[4096];
    idm__sweep_path(p, sizeof p, c, "runs", r->name, "/failed.json");
    cJSON *j = cJSON_CreateObject();
    cJSON_AddStringToObject(j, "error", idm_status_name(st));
    cJSON_AddStringToObject(j, "reason", reason);
    cJSON_AddNumberToObject(j, "d", r->d);
    cJSON_AddNumberToObject(j, "rho_ratio", r->rho_ratio);
    cJSON_AddNumberToObject(j, "v_i_requested", r->vi);
    cJSON_AddNumberToObject(j, "x0_fraction", r->x0);
    if (!isnan(r->mu))
        cJSON_AddNumberToObject(j, "mu", r->mu);
    cJSON_AddNumberToObject(j, "seed", (double)r->seed);
    cJSON_AddStringToObject(j, "bed_file", bed_path);
    cJSON_AddStringToObject(j, "recorded_by", "impactdem sweep");
    cJSON_AddStringToObject(j, "program_version", IDM_VERSION_STRING);
    cJSON_AddStringToObject(j, "program_commit", idm_source_commit);
    idm__write_json(p, j, "failure record");
    cJSON_Delete(j);
}

bool idm__sweep_bed_file_exists(const exec_ctx *c, int b)
{
    char p[4096];
    idm__sweep_bed_path(c->plan, b, c->dir, p, sizeof p);
    return idm__sweep_exists(p);
}

static const char *base_name(const char *path)
{
    const char *slash = strrchr(path, '/');
    return slash ? slash + 1 : path;
}

/* A summary prints a number with 15 digits where they read back to within
 * a rounding (cJSON), so the record is the bed's value to ~1e-16; a bed
 * made by another preparation differs at the first few digits. */
static bool same_record(double recorded, double here)
{
    return fabs(recorded - here) <= 1e-12 * fmax(fabs(recorded), fabs(here));
}

/* Whether the bed about to be used is the one the plan's finished runs on
 * it ran on, as their summaries record it (grains, packing fraction and
 * surface, to 12 digits): a bed made again (a new checkout makes the beds
 * from their seeds) by a preparation that changed since would otherwise
 * mix two packings in one point. why: the first run that disagrees. */
static bool bed_is_the_one_runs_used(const exec_ctx *c, int b, int starting, const char *bed_path, const idm_bed *bed,
                                     char *why, size_t size)
{
    const idm_sweep_plan *plan = c->plan;
    for (int k = 0; k < plan->n_runs; k++) {
        /* the finished runs only: a damaged summary is made again, not believed */
        if (plan->runs[k].bed != b || k == starting || idm__sweep_run_state(c, k) != IDM__RUN_FINISHED)
            continue;
        char p[4096];
        idm__sweep_path(p, sizeof p, c, "runs", plan->runs[k].name, "/summary.json");
        cJSON *j = idm__sweep_read_json(p); /* finished: it exists */
        const cJSON *rec = j ? cJSON_GetObjectItemCaseSensitive(j, "bed") : NULL;
        const cJSON *g = cJSON_GetObjectItemCaseSensitive(rec, "grains");
        const cJSON *phi = cJSON_GetObjectItemCaseSensitive(rec, "packing_fraction");
        const cJSON *top = cJSON_GetObjectItemCaseSensitive(rec, "surface_y");
        const cJSON *file = cJSON_GetObjectItemCaseSensitive(rec, "file"); /* a run on another bed file: not this one's */
        bool same = true;
        if (cJSON_IsString(file) && strcmp(base_name(file->valuestring), base_name(bed_path)) == 0 &&
            cJSON_IsNumber(g) && cJSON_IsNumber(phi) && cJSON_IsNumber(top)) {
            same = (int)g->valuedouble == bed->n && same_record(phi->valuedouble, bed->props.packing_fraction) &&
                   same_record(top->valuedouble, bed->props.surface_y);
            if (!same)
                snprintf(why, size,
                         "the bed is not the one run %s ran on (%d grains, packing fraction %.17g, surface at %.17g m "
                         "against %d, %.17g and %.17g m here): it was made again by a preparation that differs from "
                         "the one that made that run's; restore that bed file, or remove the runs made on the old "
                         "one to make them again on this one",
                         plan->runs[k].name, (int)g->valuedouble, phi->valuedouble, top->valuedouble, bed->n,
                         bed->props.packing_fraction, bed->props.surface_y);
        }
        cJSON_Delete(j);
        if (!same)
            return false;
    }
    return true;
}

/* One run, in this process. Returns its outcome; *stop is set if interrupted. */
int idm__sweep_do_run(exec_ctx *c, int k, bool *stop)
{
    const idm_sweep_plan *plan = c->plan;
    const idm_sweep_run *r = &plan->runs[k];
    const idm_sweep_bed *b = &plan->beds[r->bed];
    char dir[4096], bed_path[4096], name[96];
    idm__sweep_path(dir, sizeof dir, c, "runs", r->name, "");
    snprintf(name, sizeof name, "bed-%s", b->tag);
    idm__sweep_bed_path(plan, r->bed, c->dir, bed_path, sizeof bed_path);
    if (idm__make_dir(dir, false) != IDM_OK) {
        idm__sweep_logf(c, "run %s: %s", r->name, idm_last_error());
        return OUT_PENDING;
    }
    if (c->loaded_bed != r->bed) {
        if (c->loaded_bed >= 0)
            idm_bed_free(&c->bed);
        c->loaded_bed = -1;
        char failed[4096];
        idm__sweep_path(failed, sizeof failed, c, "beds", name, ".failed");
        idm_status st = IDM_OK;
        char reason[1400];
        if (!idm__sweep_exists(bed_path)) {
            char *why = idm__sweep_read_text(failed);
            if (why && why[0] && why[strlen(why) - 1] == '\n')
                why[strlen(why) - 1] = '\0';
            snprintf(reason, sizeof reason, "no bed: %s", why ? why : "the bed file is missing");
            free(why);
            st = IDM_ERR_IO;
        } else if ((st = idm_bed_load(&c->bed, bed_path)) != IDM_OK) {
            snprintf(reason, sizeof reason, "%s", idm_last_error());
        } else if (idm__sweep_exists(failed)) {
            char *why = idm__sweep_read_text(failed);
            snprintf(reason, sizeof reason, "%s", why ? why : "the bed was refused");
            free(why);
            idm_bed_free(&c->bed);
            st = IDM_ERR_CONFIG;
        } else if (!bed_is_the_one_runs_used(c, r->bed, k, bed_path, &c->bed, reason, sizeof reason)) {
            idm_bed_free(&c->bed);
            st = IDM_ERR_CONFIG;
        }
        if (st != IDM_OK) {
            idm__sweep_write_run_failure(c, k, bed_path, st, reason);
            idm__sweep_logf(c, "run %s: FAILED: %s", r->name, reason);
            return OUT_FAILED;
        }
        c->loaded_bed = r->bed;
    }
    idm_params p = plan->params;
    p.impact.diameter = r->d;
    p.impact.density_ratio = r->rho_ratio;
    p.impact.impact_speed = r->vi;
    p.impact.x0 = r->x0;
    if (!isnan(r->mu))
        p.friction.mu = r->mu;
    /* the bed's geometry as it records it (checked: idm__sweep_bed_refused) */
    p.bed.seed = r->seed;
    p.bed.width = c->bed.params.bed.width;
    p.bed.height = c->bed.params.bed.height;
    p.bed.grains = c->bed.params.bed.grains;
    if (c->threads > 0)
        p.integration.threads = c->threads;
    if (c->action[k] == ACT_RERUN) { /* the damaged summary is kept aside, not overwritten */
        char why[1200], summary[4200], aside[4200];
        if (idm__sweep_run_state_why(c, k, why, sizeof why) == IDM__RUN_DAMAGED) {
            snprintf(summary, sizeof summary, "%s/summary.json", dir);
            snprintf(aside, sizeof aside, "%s/summary.damaged.json", dir);
            if (rename(summary, aside) == 0)
                idm__sweep_logf(c, "run %s: %s: kept as summary.damaged.json, running it again", r->name, why);
        }
    }
    /* the sweep decides from the folder's state (above): a run it starts
     * afresh replaces what an earlier, unfinished attempt left */
    idm_impact_options io = {.out_dir = dir, .bed_path = bed_path, .quiet = true,
                             .stop_requested = c->o->stop_requested, .stop_ctx = c->o->stop_ctx,
                             .resume = c->action[k] == ACT_RESUME, .overwrite = c->action[k] != ACT_RESUME,
                             .png = false, .dump = false};
    row_progress rp = {c, k, idm_clock_seconds(), 0.0, -1.0, c->bed.n, p.integration.dt};
    if (c->size == 1 && c->parallel <= 1) { /* one process: no parent prints for it */
        io.on_row = idm__sweep_progress_during_run;
        io.on_row_ctx = &rp;
    }
    idm_impact_result res;
    double t0 = idm_clock_seconds();
    idm_status st = idm_impact_run(&p, &c->bed, &io, &res);
    char failed_path[4096];
    idm__sweep_path(failed_path, sizeof failed_path, c, "runs", r->name, "/failed.json");
    if (io.resume && st != IDM_OK && st != IDM_ERR_INTERRUPTED && !idm__sweep_exists(failed_path)) {
        /* the checkpoint could not be used: the run is deterministic, start it again */
        idm__sweep_logf(c, "run %s: cannot resume (%s); starting it again", r->name, idm_last_error());
        io.resume = false;
        io.overwrite = true;
        st = idm_impact_run(&p, &c->bed, &io, &res);
    }
    if (st == IDM_ERR_INTERRUPTED) {
        idm__sweep_logf(c, "run %s: interrupted after a checkpoint", r->name);
        *stop = true;
        return OUT_PENDING;
    }
    c->cost_done += r->cost;
    c->finished_here++;
    if (st != IDM_OK) {
        char msg[1024];
        snprintf(msg, sizeof msg, "%s", idm_last_error());
        if (!idm__sweep_exists(failed_path))
            idm__sweep_write_run_failure(c, k, bed_path, st, msg);
        idm__sweep_logf(c, "run %s: FAILED (%s): %s", r->name, idm_status_name(st), msg);
        return OUT_FAILED;
    }
    idm__sweep_logf(c, "run %s: delta = %.4g mm (%.3g d), t_s = %.4g ms, %.1f s wall%s", r->name, 1e3 * res.delta,
          res.delta / r->d, 1e3 * res.t_s, idm_clock_seconds() - t0,
          res.touched_floor ? " (warning: reached the floor)" : "");
    return OUT_DONE;
}
