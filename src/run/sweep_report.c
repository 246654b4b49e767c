/* sweep.json (sweep_exec.h): every run of the plan with its state, what
 * this invocation did, and what every invocation before it did (a rerun of a
 * finished sweep must not erase the record of the one that did the work). */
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

static const char *ACTION_NAMES[] = {"none",    "skipped (done)", "skipped (failed)",       "ran",
                                     "resumed", "retried",        "rerun (summary damaged)"};
static const char *OUTCOME_NAMES[] = {"unknown", "done", "failed", "pending"};

static void add_run_entry(const exec_ctx *c, cJSON *arr, int k)
{
    const idm_sweep_run *r = &c->plan->runs[k];
    cJSON *o = cJSON_CreateObject();
    cJSON_AddStringToObject(o, "name", r->name);
    char rel[IDM_SWEEP_NAME_SIZE + 8];
    snprintf(rel, sizeof rel, "runs/%s", r->name);
    cJSON_AddStringToObject(o, "dir", rel);
    cJSON_AddStringToObject(o, "series", c->plan->series_names[r->series]);
    cJSON_AddNumberToObject(o, "d", r->d);
    cJSON_AddNumberToObject(o, "rho_ratio", r->rho_ratio);
    cJSON_AddNumberToObject(o, "vi", r->vi);
    cJSON_AddNumberToObject(o, "x0", r->x0);
    if (!isnan(r->mu))
        cJSON_AddNumberToObject(o, "mu", r->mu);
    cJSON_AddNumberToObject(o, "seed", (double)r->seed);
    char bed[1100];
    snprintf(bed, sizeof bed, "beds/bed-%s.h5", c->plan->beds[r->bed].tag);
    cJSON_AddStringToObject(o, "bed", c->plan->beds[r->bed].file ? c->plan->beds[r->bed].file : bed);
    cJSON_AddNumberToObject(o, "delta_estimate", r->delta_estimate);
    cJSON_AddNumberToObject(o, "cost_estimate", r->cost);
    int out = c->outcome[k];
    cJSON_AddStringToObject(o, "status", OUTCOME_NAMES[out]);
    cJSON_AddStringToObject(o, "action", ACTION_NAMES[c->action[k]]);
    cJSON_AddBoolToObject(o, "ran_now", c->action[k] >= ACT_RUN && out != OUT_PENDING);
    char p[4096];
    idm__sweep_path(p, sizeof p, c, "runs", r->name, out == OUT_DONE ? "/summary.json" : "/failed.json");
    cJSON *j = out == OUT_DONE || out == OUT_FAILED ? idm__sweep_read_json(p) : NULL;
    if (j && out == OUT_DONE) {
        const char *keys[] = {"delta", "t_s", "v_i", "H", "rise", "wall_seconds", "steps", "grains"};
        for (size_t i = 0; i < sizeof keys / sizeof keys[0]; i++) {
            cJSON *v = cJSON_GetObjectItemCaseSensitive(j, keys[i]);
            if (cJSON_IsNumber(v))
                cJSON_AddNumberToObject(o, keys[i], v->valuedouble);
        }
        cJSON *tf = cJSON_GetObjectItemCaseSensitive(j, "touched_floor");
        cJSON_AddBoolToObject(o, "touched_floor", cJSON_IsTrue(tf));
        cJSON *sr = cJSON_GetObjectItemCaseSensitive(j, "stop_reason");
        if (cJSON_IsString(sr))
            cJSON_AddStringToObject(o, "stop_reason", sr->valuestring);
    } else if (out == OUT_FAILED) {
        cJSON *e = j ? cJSON_GetObjectItemCaseSensitive(j, "error") : NULL;
        cJSON *why = j ? cJSON_GetObjectItemCaseSensitive(j, "reason") : NULL;
        cJSON_AddStringToObject(o, "error", cJSON_IsString(e) ? e->valuestring : "unknown");
        cJSON_AddStringToObject(o, "reason", cJSON_IsString(why) ? why->valuestring : "failed.json unreadable");
    }
    cJSON_Delete(j);
    cJSON_AddItemToArray(arr, o);
}

/* One invocation's line of the history: when, by what, how, and what it did. */
static cJSON *invocation_entry(const char *finished, const char *commit, const char *mode, int workers, int threads,
                               int interrupted, double wall, int ran, int resumed, int beds_prepared)
{
    cJSON *o = cJSON_CreateObject();
    cJSON_AddStringToObject(o, "finished", finished);
    cJSON_AddStringToObject(o, "program_commit", commit);
    cJSON_AddStringToObject(o, "mode", mode);
    cJSON_AddNumberToObject(o, "workers", workers);
    cJSON_AddNumberToObject(o, "threads", threads);
    cJSON_AddBoolToObject(o, "interrupted", interrupted);
    cJSON_AddNumberToObject(o, "wall_seconds", wall);
    cJSON_AddNumberToObject(o, "ran", ran);
    cJSON_AddNumberToObject(o, "resumed", resumed);
    cJSON_AddNumberToObject(o, "beds_prepared", beds_prepared);
    return o;
}

static const char *str_of(const cJSON *o, const char *key)
{
    const cJSON *v = cJSON_GetObjectItemCaseSensitive(o, key);
    return cJSON_IsString(v) ? v->valuestring : "unknown";
}

static double num_of(const cJSON *o, const char *key)
{
    const cJSON *v = cJSON_GetObjectItemCaseSensitive(o, key);
    return cJSON_IsNumber(v) ? v->valuedouble : 0;
}

/* The earlier invocations, from the sweep.json this one replaces: its own
 * history, or (a record written before histories were kept) its top-level
 * fields as one entry. A record that does not parse is kept aside as
 * sweep.damaged.json, and the history starts again. */
static cJSON *earlier_invocations(const char *path, const char *dir)
{
    cJSON *old = idm__sweep_read_json(path);
    if (!old && access(path, F_OK) == 0) {
        char aside[4200];
        snprintf(aside, sizeof aside, "%.4000s/sweep.damaged.json", dir);
        rename(path, aside);
    }
    cJSON *h = NULL;
    if (old) {
        cJSON *kept = cJSON_GetObjectItemCaseSensitive(old, "invocations");
        if (cJSON_IsArray(kept)) {
            h = cJSON_DetachItemViaPointer(old, kept);
        } else {
            const cJSON *t = cJSON_GetObjectItemCaseSensitive(old, "totals");
            h = cJSON_CreateArray();
            cJSON_AddItemToArray(h, invocation_entry(str_of(old, "finished"), str_of(old, "program_commit"),
                                                     str_of(old, "mode"), (int)num_of(old, "workers"),
                                                     (int)num_of(old, "threads"),
                                                     cJSON_IsTrue(cJSON_GetObjectItemCaseSensitive(old, "interrupted")),
                                                     num_of(old, "wall_seconds"), (int)num_of(t, "ran"),
                                                     (int)num_of(t, "resumed"), (int)num_of(t, "beds_prepared")));
        }
    }
    cJSON_Delete(old);
    return h ? h : cJSON_CreateArray();
}

/* An invocation that found every run done and did nothing has nothing to
 * record: it leaves an intact record of the same plan and outcome as it is,
 * so that committed records change only when runs do. (One that met failed
 * runs is recorded: it exits 1 and says which.) */
static bool nothing_to_record(const char *record, const exec_ctx *c, const idm_sweep_report *rep)
{
    if (rep->ran || rep->resumed || rep->rerun_damaged || rep->beds_prepared || rep->beds_failed || rep->failed ||
        rep->pending || rep->interrupted)
        return false;
    cJSON *old = idm__sweep_read_json(record);
    if (!old)
        return false;
    const cJSON *t = cJSON_GetObjectItemCaseSensitive(old, "totals");
    bool same = strcmp(str_of(old, "plan"), c->plan->path) == 0 &&
                cJSON_IsArray(cJSON_GetObjectItemCaseSensitive(old, "invocations")) &&
                (int)num_of(t, "runs") == rep->runs && (int)num_of(t, "done") == rep->done;
    cJSON_Delete(old);
    return same;
}

idm_status idm__sweep_write_json(const exec_ctx *c, const idm_sweep_report *rep, int workers, bool *written)
{
    char record[4096];
    snprintf(record, sizeof record, "%s/sweep.json", c->dir);
    *written = !nothing_to_record(record, c, rep);
    if (!*written)
        return IDM_OK;
    const char *mode = c->size > 1 ? "mpi" : (workers > 1 ? "local workers" : "one process");
    cJSON *j = cJSON_CreateObject();
    char now[40];
    idm__sweep_iso_now(now, sizeof now);
    cJSON_AddStringToObject(j, "plan", c->plan->path);
    cJSON_AddStringToObject(j, "out", c->dir);
    cJSON_AddStringToObject(j, "finished", now);
    cJSON_AddStringToObject(j, "program_version", IDM_VERSION_STRING);
    cJSON_AddStringToObject(j, "program_commit", idm_source_commit);
    cJSON_AddStringToObject(j, "mode", mode);
    cJSON_AddNumberToObject(j, "ranks", c->size);
    cJSON_AddNumberToObject(j, "workers", workers);
    cJSON_AddNumberToObject(j, "threads", c->threads);
    cJSON_AddBoolToObject(j, "interrupted", rep->interrupted);
    cJSON_AddNumberToObject(j, "wall_seconds", rep->wall_seconds);
    cJSON *t = cJSON_AddObjectToObject(j, "totals");
    cJSON_AddNumberToObject(t, "runs", rep->runs);
    cJSON_AddNumberToObject(t, "done", rep->done);
    cJSON_AddNumberToObject(t, "failed", rep->failed);
    cJSON_AddNumberToObject(t, "pending", rep->pending);
    cJSON_AddNumberToObject(t, "ran", rep->ran);
    cJSON_AddNumberToObject(t, "rerun_damaged", rep->rerun_damaged);
    cJSON_AddNumberToObject(t, "resumed", rep->resumed);
    cJSON_AddNumberToObject(t, "skipped_done", rep->skipped_done);
    cJSON_AddNumberToObject(t, "skipped_failed", rep->skipped_failed);
    cJSON_AddNumberToObject(t, "beds", c->plan->n_beds);
    cJSON_AddNumberToObject(t, "beds_prepared", rep->beds_prepared);
    cJSON_AddNumberToObject(t, "beds_reused", rep->beds_reused);
    cJSON_AddNumberToObject(t, "beds_failed", rep->beds_failed);
    double rs, bs;
    idm_sweep_plan_cost(c->plan, &rs, &bs);
    cJSON_AddNumberToObject(t, "estimated_run_particle_steps", rs);
    cJSON_AddNumberToObject(t, "estimated_bed_particle_steps", bs);
    cJSON *beds = cJSON_AddArrayToObject(j, "beds");
    static const char *bed_states[] = {"absent (not needed this time)", "reused", "prepared", "failed"};
    for (int i = 0; i < c->plan->n_beds; i++) {
        const idm_sweep_bed *b = &c->plan->beds[i];
        cJSON *o = cJSON_CreateObject();
        char f[96];
        snprintf(f, sizeof f, "beds/bed-%s.h5", b->tag);
        cJSON_AddStringToObject(o, "file", b->file ? b->file : f);
        cJSON_AddBoolToObject(o, "named", b->file != NULL);
        cJSON_AddNumberToObject(o, "width", b->width);
        cJSON_AddNumberToObject(o, "height", b->height);
        cJSON_AddNumberToObject(o, "grains", b->grains);
        cJSON_AddNumberToObject(o, "seed", (double)b->seed);
        if (!isnan(b->mu))
            cJSON_AddNumberToObject(o, "mu", b->mu);
        cJSON_AddNumberToObject(o, "runs", b->n_runs);
        cJSON_AddNumberToObject(o, "deepest_estimate", b->deepest);
        cJSON_AddStringToObject(o, "status", bed_states[c->bed_state[i]]);
        if (c->bed_state[i] == 3) {
            char p[4096], name[96];
            snprintf(name, sizeof name, "bed-%s", b->tag);
            idm__sweep_path(p, sizeof p, c, "beds", name, ".failed");
            char *why = idm__sweep_read_text(p);
            if (why && why[0] && why[strlen(why) - 1] == '\n')
                why[strlen(why) - 1] = '\0';
            cJSON_AddStringToObject(o, "reason", why ? why : "");
            free(why);
        }
        cJSON_AddItemToArray(beds, o);
    }
    cJSON *runs = cJSON_AddArrayToObject(j, "runs");
    for (int k = 0; k < c->plan->n_runs; k++)
        add_run_entry(c, runs, k);
    cJSON *history = earlier_invocations(record, c->dir);
    cJSON_AddItemToArray(history, invocation_entry(now, idm_source_commit, mode, workers, c->threads, rep->interrupted,
                                                   rep->wall_seconds, rep->ran, rep->resumed, rep->beds_prepared));
    double total_wall = 0;
    const cJSON *e;
    cJSON_ArrayForEach(e, history) total_wall += num_of(e, "wall_seconds");
    cJSON_AddNumberToObject(t, "wall_seconds_all_invocations", total_wall);
    cJSON_AddItemToObject(j, "invocations", history);
    idm_status st = idm__write_json(record, j, "sweep record");
    cJSON_Delete(j);
    return st;
}
