/* A sweep's progress lines (sweep_exec.h): the counts, the cost done and
 * left, and the ETA, in one process or watched over the workers. */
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

double idm__sweep_remaining_cost(const exec_ctx *c)
{
    double s = 0;
    for (int k = 0; k < c->plan->n_runs; k++)
        if (c->action[k] >= ACT_RUN && c->outcome[k] == OUT_UNKNOWN)
            s += c->plan->runs[k].cost;
    return s;
}

/* The largest part of a run in progress the ETA counts as done: a run may
 * go on past the simulated time the plan expects of it. */

double idm__sweep_run_progress(const char *series_path, double sim_time, double cap)
{
    if (!(sim_time > 0))
        return 0;
    FILE *f = idm__input_fopen(series_path, "series");
    if (!f)
        return 0;
    char buf[4097];
    size_t n = 0;
    if (fseek(f, 0, SEEK_END) == 0) {
        long size = ftell(f);
        long from = size > 4096 ? size - 4096 : 0;
        if (size > 0 && fseek(f, from, SEEK_SET) == 0)
            n = fread(buf, 1, 4096, f);
    }
    fclose(f);
    buf[n] = '\0';
    /* the last whole row: the text after the last-but-one newline, up to the last */
    char *end = n > 0 ? strrchr(buf, '\n') : NULL;
    if (!end)
        return 0;
    *end = '\0';
    char *row = strrchr(buf, '\n');
    row = row ? row + 1 : buf;
    char *after;
    const double t = strtod(row, &after);
    if (after == row || *after != ',' || !isfinite(t) || t <= 0)
        return 0; /* the header, or a row cut by the 4 kB window */
    const double x = t / sim_time;
    return x < cap ? x : cap;
}

/* Local sweeps prepare beds while runs go on, so the time so far holds bed
 * preparations and what is left holds the beds still to prepare: both
 * enter the ETA at their estimated cost (under MPI the beds are made
 * before the runs' clock starts). */
static void bed_costs(const exec_ctx *c, double *done, double *todo)
{
    *done = *todo = 0;
    if (c->size > 1 || !c->bed_at_start)
        return;
    for (int b = 0; b < c->plan->n_beds; b++) {
        if (c->bed_at_start[b])
            continue;
        if (idm__sweep_bed_file_exists(c, b)) {
            *done += c->plan->beds[b].cost;
            continue;
        }
        for (int k = 0; k < c->plan->n_runs; k++)
            if (c->plan->runs[k].bed == b && c->action[k] >= ACT_RUN && !idm__sweep_run_has(c, k, "/summary.json") &&
                !idm__sweep_run_has(c, k, "/failed.json")) {
                *todo += c->plan->beds[b].cost;
                break;
            }
    }
}

/* room for the ETA's text with its notes and a run's name */

void idm__sweep_eta_format(char *out, size_t size, double seconds, const char *note, const char *past)
{
    const double e = seconds > 0 && isfinite(seconds) ? fmin(seconds, 3.6e9) : 0; /* at most 1e6 h: an int */
    const int n = snprintf(out, size, "ETA %s%dh%02dm%02ds%s", past ? "at least " : "", (int)(e / 3600),
                           (int)fmod(e / 60, 60), (int)fmod(e, 60), note ? note : "");
    if (past && n >= 0 && (size_t)n < size)
        snprintf(out + n, size - (size_t)n, " (%s is past the simulated time the plan expects of it)", past);
}

/* From the finished runs' own speed when there are any (robust to a sweep
 * stopped and continued, or paused: the runs' cost is what is left times
 * what a run's particle-step took, over the runs going on at once), or in
 * one process from the run going on, over the last progress interval of at
 * least LIVE_MIN_SECONDS (this machine, these threads, now: done runs may
 * have run on other thread counts or beside other workers; after the run
 * the last one's); before either, from the plan's estimate at
 * --ns-per-step. */
void idm__sweep_eta_text(const exec_ctx *c, double remaining, const char *past, char *out, size_t size)
{
    double beds_done, beds_todo;
    bed_costs(c, &beds_done, &beds_todo);
    double ns, ratio;
    const int measured = idm_sweep_measured_speed(c->plan, c->dir, c->threads, &ns, &ratio, NULL);
    if (measured > 0 || c->live_ns > 0) {
        if (c->live_ns > 0)
            ns = c->live_ns;
        if (measured == 0)
            ratio = 1.0; /* no done run says how far off the plan's step counts are */
        const double eta = (remaining * ratio + beds_todo) * ns * 1e-9 / (c->parallel > 0 ? c->parallel : 1);
        idm__sweep_eta_format(out, size, eta, c->live_ns > 0 ? " (at this sweep's present speed)" : NULL, past);
        return;
    }
    remaining += beds_todo;
    const double cost_done = c->cost_done + beds_done;
    double elapsed = idm_clock_seconds() - c->t_runs;
    double rate = c->cost_done > 0 && elapsed > 0 ? cost_done / elapsed
                                                  : 1e9 / (c->o->ns_per_step > 0 ? c->o->ns_per_step
                                                                                : IDM_SWEEP_NS_PER_STEP);
    idm__sweep_eta_format(out, size, remaining / rate, c->cost_done > 0 ? NULL : " (estimated)", past);
}

/* --progress-every: how often a progress line comes during runs, at least */
double idm__sweep_progress_interval(const exec_ctx *c)
{
    return c->o->progress_seconds > 0 ? c->o->progress_seconds : 300.0;
}



/* The run's speed over the last progress interval is used for the ETA once
 * that spans this long (the first steps hold the load and the first build) */
#define LIVE_MIN_SECONDS 60.0

double idm__sweep_live_ns(double grains, double dt, double t0, double wall0, double t, double wall)
{
    const double steps = (t - t0) / dt;
    return grains > 0 && dt > 0 && steps >= 1 && wall > wall0 ? (wall - wall0) * 1e9 / (grains * steps) : 0.0;
}

void idm__sweep_progress_during_run(void *ctx, double t)
{
    row_progress *rp = ctx;
    const double now = idm_clock_seconds();
    if (rp->wall0 < 0) {
        rp->t0 = t;
        rp->wall0 = now;
    }
    if (now - rp->last_print < idm__sweep_progress_interval(rp->c))
        return;
    rp->last_print = now;
    exec_ctx *c = rp->c;
    if (now - rp->wall0 >= fmin(LIVE_MIN_SECONDS, idm__sweep_progress_interval(c))) {
        /* over the last interval only: a pause (SIGSTOP) or a slow spell of
         * the host leaves the ETA with the next interval */
        c->live_ns = idm__sweep_live_ns(rp->grains, rp->dt, rp->t0, rp->wall0, t, now);
        rp->t0 = t;
        rp->wall0 = now;
    }
    const idm_sweep_run *r = &c->plan->runs[rp->k];
    int d, f, running, rem;
    idm__sweep_count_progress(c, false, &d, &f, &running, &rem);
    const double part = r->sim_time > 0 && t > 0 ? fmin(t / r->sim_time, IDM__SWEEP_RUNNING_PART_MAX) : 0.0;
    char eta[IDM__SWEEP_ETA_TEXT_SIZE];
    idm__sweep_eta_text(c, idm__sweep_remaining_cost(c) - r->cost * part, part >= IDM__SWEEP_RUNNING_PART_MAX ? r->name : NULL, eta, sizeof eta);
    idm__sweep_logf(c, "%d done, %d failed, 1 running (%s at t = %.3g s), %d remaining, %s", d, f, r->name, t,
          rem > 0 ? rem - 1 : 0, eta);
}

void idm__sweep_progress_line(exec_ctx *c, int done, int failed, int running, int remaining)
{
    char eta[IDM__SWEEP_ETA_TEXT_SIZE];
    idm__sweep_eta_text(c, idm__sweep_remaining_cost(c), NULL, eta, sizeof eta);
    idm__sweep_logf(c, "%d done, %d failed, %d running, %d remaining, %s", done, failed, running, remaining, eta);
}

/* Counts over the runs this invocation executes (action >= ACT_RUN). */
void idm__sweep_count_progress(exec_ctx *c, bool from_disk, int *done, int *failed, int *running, int *remaining)
{
    *done = *failed = *running = *remaining = 0;
    for (int k = 0; k < c->plan->n_runs; k++) {
        if (c->action[k] < ACT_RUN)
            continue;
        int out = c->outcome[k];
        if (from_disk && out == OUT_UNKNOWN) {
            char item[IDM_SWEEP_NAME_SIZE + 8];
            snprintf(item, sizeof item, "run-%s", c->plan->runs[k].name);
            if (idm__sweep_run_has(c, k, "/summary.json"))
                out = OUT_DONE;
            else if (c->action[k] != ACT_RETRY && idm__sweep_run_has(c, k, "/failed.json"))
                out = OUT_FAILED;
            else if (idm__sweep_claim_owner(c, item) > 0)
                out = -1;
        }
        if (out == OUT_DONE)
            (*done)++;
        else if (out == OUT_FAILED)
            (*failed)++;
        else if (out == -1)
            (*running)++;
        else
            (*remaining)++;
    }
}

void idm_sweep_watch(idm_sweep_exec *c)
{
    int *last = c->watch_counts;
    double *last_print = &c->watch_printed;
    {
        int v[4];
        idm__sweep_count_progress(c, true, &v[0], &v[1], &v[2], &v[3]);
        double now = idm_clock_seconds();
        if ((memcmp(v, last, sizeof v) != 0 && now - *last_print > 2.0) || now - *last_print > idm__sweep_progress_interval(c)) {
            /* the cost finished so far, for the ETA */
            c->cost_done = 0;
            for (int k = 0; k < c->plan->n_runs; k++)
                if (c->action[k] >= ACT_RUN &&
                    (idm__sweep_run_has(c, k, "/summary.json") || (c->action[k] != ACT_RETRY && idm__sweep_run_has(c, k, "/failed.json"))))
                    c->cost_done += c->plan->runs[k].cost;
            /* what is left: the runs not finished, less the part of
             * those running that their series already holds */
            double rem = 0;
            const char *past = NULL;
            for (int k = 0; k < c->plan->n_runs; k++)
                if (c->action[k] >= ACT_RUN && !idm__sweep_run_has(c, k, "/summary.json") &&
                    !(c->action[k] != ACT_RETRY && idm__sweep_run_has(c, k, "/failed.json"))) {
                    char series[4096];
                    idm__sweep_path(series, sizeof series, c, "runs", c->plan->runs[k].name, "/series.csv");
                    const double part = idm__sweep_run_progress(series, c->plan->runs[k].sim_time, IDM__SWEEP_RUNNING_PART_MAX);
                    rem += c->plan->runs[k].cost * (1.0 - part);
                    if (part >= IDM__SWEEP_RUNNING_PART_MAX)
                        past = c->plan->runs[k].name;
                }
            char eta[IDM__SWEEP_ETA_TEXT_SIZE];
            idm__sweep_eta_text(c, rem, past, eta, sizeof eta);
            idm__sweep_logf(c, "%d done, %d failed, %d running, %d remaining, %s", v[0], v[1], v[2], v[3], eta);
            memcpy(last, v, sizeof v);
            *last_print = now;
        }
    }
}
