/* Sweep execution: beds, then runs, restartable, on local worker processes
 * or MPI ranks (sweep.h, docs/sweeps.md).
 *
 * State lives in the file system only (run/run_folder.h): a run is done
 * when its folder holds a summary.json that verifies, failed when it holds
 * failed.json, resumable when it holds checkpoint.h5; a damaged summary is
 * kept as summary.damaged.json and the run made again. Nothing else is
 * remembered between invocations, so a sweep killed at any moment is
 * continued by running it again.
 *
 * Sharing out the work:
 *  - one process (workers = 1) or local workers: the runs are taken bed by
 *    bed, the bed whose runs cost least per run first, and a bed is
 *    prepared when its first run comes up, so a sweep that takes days gives
 *    complete series from the first hours (all beds first would spend the
 *    first hours on beds alone).
 *  - local workers: N processes the program starts (idm_sweep_workers: the
 *    library does not fork; src/cli/sweep_workers.c); each walks the same deterministic
 *    list and takes an item by creating DIR/claims/<item> with
 *    O_CREAT | O_EXCL (atomic on a local file system), so no item runs twice
 *    and a fast worker takes more; a worker that meets a bed another one is
 *    preparing goes on to the next bed's runs and comes back for it. The
 *    parent only waits, prints progress and writes sweep.json. (Rejected:
 *    pre-assigning round-robin, which leaves a worker idle when its share
 *    happens to be cheap.)
 *  - MPI ranks: no claims (ranks may not share a file system with O_EXCL
 *    semantics): the beds to make are dealt to the ranks by their estimated
 *    cost (idm__sweep_deal, the same on every rank), then a barrier, then
 *    the runs to do are dealt the same way; rank 0 collects every run's
 *    outcome with an element-wise max reduction and writes sweep.json.
 *    (Dealing k % N, the earlier rule, gave rank r every run of index r mod
 *    N: on a grid of five speeds over five ranks, one rank all the fastest
 *    throws.)
 * The library has no MPI: the program passes barrier and reduction functions
 * (idm_sweep_comm).
 */
#include "impactdem/sweep.h"

#include <cJSON.h>
#include <errno.h>
#include <fcntl.h>
#include <math.h>
#include <signal.h> /* kill(pid, 0) only: whether a lock's or a claim's process still lives */
#include <stdarg.h>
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
#include "run/sweep_exec.h"
#include "run/sweep_internal.h"
#include "util/clock.h"

/* ------------------------------------------------------------ helpers */

void idm__sweep_logf(const exec_ctx *c, const char *fmt, ...) __attribute__((format(printf, 2, 3)));

/* ---------------------------------------------------------------- lock */

/* ---------------------------------------------------------------- beds */

/* ---------------------------------------------------------------- runs */

/* ---------------------------------------------------- local workers */

/* The order runs are taken in. MPI: the plan's (run k on rank k % N).
 * Local: grouped by bed, the bed with the smallest estimated cost per run
 * (its preparation shared out over its runs) first, plan order within a
 * bed; ties keep the plan's order of first use. */
static int *run_order(const idm_sweep_plan *plan, bool by_bed)
{
    int *order = malloc((size_t)(plan->n_runs > 0 ? plan->n_runs : 1) * sizeof *order);
    int *beds = malloc((size_t)(plan->n_beds > 0 ? plan->n_beds : 1) * sizeof *beds);
    double *per_run = calloc((size_t)(plan->n_beds > 0 ? plan->n_beds : 1), sizeof *per_run);
    if (!order || !beds || !per_run) {
        free(order);
        free(beds);
        free(per_run);
        return NULL;
    }
    for (int k = 0; k < plan->n_runs; k++)
        order[k] = k;
    if (by_bed) {
        for (int i = 0; i < plan->n_beds; i++)
            per_run[i] = plan->beds[i].cost;
        for (int k = 0; k < plan->n_runs; k++)
            per_run[plan->runs[k].bed] += plan->runs[k].cost;
        int nb = 0;
        for (int k = 0; k < plan->n_runs; k++) { /* beds in order of first use */
            int b = plan->runs[k].bed, seen = 0;
            for (int q = 0; q < nb; q++)
                seen |= beds[q] == b;
            if (!seen)
                beds[nb++] = b;
        }
        for (int i = 0; i < nb; i++)
            per_run[beds[i]] /= plan->beds[beds[i]].n_runs > 0 ? plan->beds[beds[i]].n_runs : 1;
        for (int i = 1; i < nb; i++) /* stable insertion sort: a handful of beds */
            for (int q = i; q > 0 && per_run[beds[q]] < per_run[beds[q - 1]]; q--) {
                int t = beds[q];
                beds[q] = beds[q - 1];
                beds[q - 1] = t;
            }
        int m = 0;
        for (int i = 0; i < nb; i++)
            for (int k = 0; k < plan->n_runs; k++)
                if (plan->runs[k].bed == beds[i])
                    order[m++] = k;
    }
    free(beds);
    free(per_run);
    return order;
}

/* Local sweeps: is bed b ready for a run? The first worker to need it
 * claims it and checks or prepares it (do_bed), then marks the claim
 * ready; a worker that finds it claimed but not ready sets *waiting and
 * moves on. A bed whose preparer died stays unready: its runs are left
 * pending for the next invocation. */
static bool bed_ready(exec_ctx *c, int b, bool claims, bool *waiting)
{
    if (c->bed_known[b])
        return true;
    char item[96], ready[4096];
    snprintf(item, sizeof item, "bed-%s", c->plan->beds[b].tag);
    snprintf(ready, sizeof ready, "%s/claims/%s.ready", c->dir, item);
    if (!claims || idm__sweep_claim(c, item)) {
        if (!idm__sweep_do_bed(c, b))
            return false; /* stopped by a signal: not ready, and the worker stops */
        c->bed_known[b] = true;
        if (claims) {
            FILE *f = fopen(ready, "w");
            if (f)
                fclose(f);
        }
        return true;
    }
    if (idm__sweep_exists(ready)) {
        c->bed_known[b] = true;
        return true;
    }
    long owner = idm__sweep_claim_owner(c, item);
    if (owner > 0 && kill((pid_t)owner, 0) == 0)
        *waiting = true;
    return false;
}

/* The work of one worker process (or of the only process): returns exit code
 * 0, 3 if interrupted. */
static int worker_loop(exec_ctx *c, bool claims)
{
    bool stop = false;
    int done = 0, failed = 0;
    const bool lazy = c->size == 1; /* local sweeps prepare beds on demand */
    for (;;) {
        bool waiting = false;
        for (int q = 0; q < c->plan->n_runs && !stop; q++) {
            const int k = c->order[q];
            if (idm__sweep_stop_now(c)) {
                stop = true;
                break;
            }
            if (c->action[k] < ACT_RUN || c->outcome[k] != OUT_UNKNOWN)
                continue;
            if (c->size > 1 && c->run_rank[k] != c->rank)
                continue;
            if (lazy && !bed_ready(c, c->plan->runs[k].bed, claims, &waiting))
                continue;
            char item[IDM_SWEEP_NAME_SIZE + 8];
            snprintf(item, sizeof item, "run-%s", c->plan->runs[k].name);
            if (claims && !idm__sweep_claim(c, item))
                continue;
            if (idm__sweep_stop_now(c)) {
                stop = true;
                break;
            }
            c->outcome[k] = idm__sweep_do_run(c, k, &stop);
            if (c->outcome[k] == OUT_DONE)
                done++;
            else if (c->outcome[k] == OUT_FAILED)
                failed++;
            /* back to the top: the earliest run still free comes next, so a
             * worker that has just prepared a later bed still finishes the
             * cheaper series first (claims make a rescan cheap) */
            const int next_q = claims ? -1 : q;
            if (!claims) { /* one process (or one rank): it knows the whole picture of its share */
                int d, f, r, rem;
                idm__sweep_count_progress(c, false, &d, &f, &r, &rem);
                if (c->size > 1) {
                    int mine = 0;
                    double rem_cost = 0;
                    for (int j = k + 1; j < c->plan->n_runs; j++)
                        if (c->action[j] >= ACT_RUN && c->run_rank[j] == c->rank) {
                            mine++;
                            rem_cost += c->plan->runs[j].cost;
                        }
                    char eta[IDM__SWEEP_ETA_TEXT_SIZE];
                    idm__sweep_eta_text(c, rem_cost, NULL, eta, sizeof eta);
                    idm__sweep_logf(c, "this rank: %d done, %d failed, %d remaining, %s", done, failed, mine, eta);
                } else {
                    idm__sweep_progress_line(c, d, f, 0, rem);
                }
            }
            q = next_q;
        }
        /* another worker is preparing a bed that runs left here need */
        if (!waiting || stop || idm__sweep_stop_now(c))
            break;
        struct timespec ts = {1, 0};
        nanosleep(&ts, NULL);
    }
    if (c->loaded_bed >= 0) {
        idm_bed_free(&c->bed);
        c->loaded_bed = -1;
    }
    return stop || idm__sweep_stop_now(c) ? 3 : 0;
}

bool idm__sweep_deal(const double *cost, const bool *todo, int n, int ranks, int *owner, double *busiest)
{
    int *by_cost = malloc((size_t)(n > 0 ? n : 1) * sizeof *by_cost);
    double *load = calloc((size_t)(ranks > 0 ? ranks : 1), sizeof *load);
    if (!by_cost || !load) {
        free(by_cost);
        free(load);
        return false;
    }
    int m = 0;
    for (int k = 0; k < n; k++) {
        owner[k] = -1;
        if (!todo[k])
            continue;
        int q = m++; /* insertion, stable: dearest first, the plan's order among equals */
        for (; q > 0 && cost[by_cost[q - 1]] < cost[k]; q--)
            by_cost[q] = by_cost[q - 1];
        by_cost[q] = k;
    }
    for (int q = 0; q < m; q++) {
        int least = 0;
        for (int r = 1; r < ranks; r++)
            if (load[r] < load[least])
                least = r;
        owner[by_cost[q]] = least;
        load[least] += cost[by_cost[q]];
    }
    if (busiest) {
        *busiest = 0.0;
        for (int r = 0; r < ranks; r++)
            *busiest = load[r] > *busiest ? load[r] : *busiest;
    }
    free(by_cost);
    free(load);
    return true;
}

/* ------------------------------------------------------ local workers */

int idm_sweep_work(idm_sweep_exec *c)
{
    const int code = worker_loop(c, true);
    fflush(NULL);
    return code;
}

void idm_sweep_worker_lost(idm_sweep_exec *c, long pid, const char *how)
{
    /* the run it held is recorded as failed */
    for (int k = 0; k < c->plan->n_runs; k++) {
        char item[IDM_SWEEP_NAME_SIZE + 8];
        snprintf(item, sizeof item, "run-%s", c->plan->runs[k].name);
        if (c->action[k] >= ACT_RUN && idm__sweep_claim_owner(c, item) == pid && !idm__sweep_run_has(c, k, "/summary.json")) {
            char why[200];
            snprintf(why, sizeof why, "worker process %ld died (%s) during this run", pid, how);
            idm__sweep_write_run_failure(c, k, "", IDM_ERR_UNSTABLE, why);
            idm__sweep_logf(c, "run %s: FAILED: %s", c->plan->runs[k].name, why);
        }
    }
}

void idm_sweep_log(const idm_sweep_exec *c, const char *fmt, ...)
{
    char line[2048];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(line, sizeof line, fmt, ap);
    va_end(ap);
    idm__sweep_logf(c, "%s", line);
}

/* The program's n workers for the runs (o->spawn), waited for. */
static idm_status run_workers(exec_ctx *c, int n)
{
    c->parallel = n;
    c->watch_printed = 0;
    for (int i = 0; i < 4; i++)
        c->watch_counts[i] = -1;
    fflush(NULL);
    idm_status st = c->o->spawn->run(c->o->spawn->ctx, c, n);
    {
        int v[4];
        idm__sweep_count_progress(c, true, &v[0], &v[1], &v[2], &v[3]);
        idm__sweep_logf(c, "%d done, %d failed, %d running, %d remaining", v[0], v[1], v[2], v[3]);
    }
    if (st != IDM_OK && st != IDM_ERR_INTERRUPTED)
        return idm_fail(st, "cannot start the sweep's worker processes (the log says why)");
    return st;
}

/* --------------------------------------------------------- sweep.json */

/* ------------------------------------------------------------ execute */

static idm_status comm_barrier(const exec_ctx *c)
{
    if (c->size > 1 && c->o->comm && c->o->comm->barrier)
        return c->o->comm->barrier(c->o->comm->user);
    return IDM_OK;
}

static idm_status comm_max(const exec_ctx *c, int *v, int n)
{
    if (c->size > 1 && c->o->comm && c->o->comm->allreduce_max)
        return c->o->comm->allreduce_max(c->o->comm->user, v, n);
    return IDM_OK;
}

idm_status idm_sweep_execute(const idm_sweep_plan *plan, const idm_sweep_options *o, idm_sweep_report *rep)
{
    memset(rep, 0, sizeof *rep);
    exec_ctx c;
    memset(&c, 0, sizeof c);
    c.plan = plan;
    c.o = o;
    c.rank = o->comm ? o->comm->rank : 0;
    c.size = o->comm && o->comm->size > 1 ? o->comm->size : 1;
    c.threads = o->threads > 0 ? o->threads : plan->params.integration.threads;
    c.loaded_bed = -1;
    c.t_start = idm_clock_seconds();
    if (!o->out_dir || !o->out_dir[0])
        return idm_fail(IDM_ERR_ARGUMENT, "sweep: no output folder");
    if (strlen(o->out_dir) >= sizeof c.dir - 300)
        return idm_fail(IDM_ERR_ARGUMENT, "sweep: output folder path too long");
    snprintf(c.dir, sizeof c.dir, "%s", o->out_dir);
    const int workers = c.size > 1 ? 1 : (o->workers > 1 ? o->workers : 1);
    const int n_runs = plan->n_runs;
    c.action = calloc((size_t)n_runs, sizeof *c.action);
    c.outcome = calloc((size_t)n_runs, sizeof *c.outcome);
    c.bed_state = calloc((size_t)plan->n_beds, sizeof *c.bed_state);
    int *codes = calloc((size_t)(n_runs + plan->n_beds + 1), sizeof *codes);
    if (!c.action || !c.outcome || !c.bed_state || !codes) {
        free(c.action);
        free(c.outcome);
        free(c.bed_state);
        free(codes);
        return idm_fail(IDM_ERR_MEMORY, "out of memory for a sweep of %d runs", n_runs);
    }

    /* folders and the lock (rank 0); every rank learns whether that worked */
    idm_status st = IDM_OK;
    bool locked = false;
    if (c.rank == 0) {
        char sub[2200];
        st = idm__make_dir(c.dir, false);
        const char *subs[] = {"beds", "runs", "claims"};
        for (int i = 0; st == IDM_OK && i < 3; i++) {
            snprintf(sub, sizeof sub, "%s/%s", c.dir, subs[i]);
            st = idm__make_dir(sub, false);
        }
        if (st == IDM_OK)
            st = idm__sweep_take_lock(&c);
        locked = st == IDM_OK;
        if (locked)
            idm__sweep_clear_claims(&c);
    }
    char first_error[1024] = "";
    if (st != IDM_OK)
        snprintf(first_error, sizeof first_error, "%s", idm_last_error());
    int flag = st != IDM_OK ? (int)st : 0;
    if (comm_max(&c, &flag, 1) != IDM_OK && flag == 0)
        flag = IDM_ERR_IO;
    if (flag != 0) {
        if (locked)
            idm__sweep_drop_lock(&c);
        free(c.action);
        free(c.outcome);
        free(c.bed_state);
        free(codes);
        if (first_error[0])
            return idm_fail((idm_status)flag, "%s", first_error);
        return idm_fail((idm_status)flag, "sweep: rank 0 could not set up '%s'", c.dir);
    }

    /* what each run needs, from the folder as it is now (before any run starts) */
    for (int k = 0; k < n_runs; k++) {
        switch (idm__sweep_run_state(&c, k)) {
        case IDM__RUN_FINISHED:
            c.action[k] = ACT_SKIP_DONE;
            c.outcome[k] = OUT_DONE;
            break;
        case IDM__RUN_DAMAGED: c.action[k] = ACT_RERUN; break;
        case IDM__RUN_FAILED:
            if (o->retry_failed) {
                c.action[k] = ACT_RETRY;
            } else {
                c.action[k] = ACT_SKIP_FAILED;
                c.outcome[k] = OUT_FAILED;
            }
            break;
        case IDM__RUN_INTERRUPTED: c.action[k] = ACT_RESUME; break;
        default: c.action[k] = ACT_RUN; break;
        }
    }
    int n_todo = 0, n_done = 0, n_failed = 0;
    for (int k = 0; k < n_runs; k++) {
        n_todo += c.action[k] >= ACT_RUN;
        n_done += c.action[k] == ACT_SKIP_DONE;
        n_failed += c.action[k] == ACT_SKIP_FAILED || c.action[k] == ACT_RETRY;
    }
    if (c.rank == 0)
        idm__sweep_logf(&c, "%d runs in '%s': %d done, %d failed%s, %d to run; %d beds; %d %s, %d threads per run", n_runs,
              c.dir, n_done, n_failed, o->retry_failed ? " (to retry)" : "", n_todo, plan->n_beds,
              c.size > 1 ? c.size : workers, c.size > 1 ? "ranks" : "workers", c.threads);

    /* beds: only those some run still needs are prepared; under MPI all of
     * them first (dealt by cost), locally each when its first run comes up
     * (worker_loop) */
    bool interrupted = false;
    bool *had = calloc((size_t)plan->n_beds, sizeof *had);
    c.bed_known = calloc((size_t)plan->n_beds, sizeof *c.bed_known);
    c.order = run_order(plan, c.size == 1);
    if (!had || !c.bed_known || !c.order)
        st = idm_fail(IDM_ERR_MEMORY, "out of memory");
    for (int i = 0; st == IDM_OK && i < plan->n_beds; i++)
        had[i] = idm__sweep_bed_file_exists(&c, i);
    c.bed_at_start = had;
    if (st == IDM_OK && c.size > 1) {
        const int nb = plan->n_beds, nr = n_runs;
        bool *needed = calloc((size_t)(nb + nr), sizeof *needed), *todo = needed + nb;
        double *cost = malloc((size_t)(nb + nr) * sizeof *cost);
        int *bed_rank = malloc((size_t)(nb > 0 ? nb : 1) * sizeof *bed_rank);
        c.run_rank = malloc((size_t)(nr > 0 ? nr : 1) * sizeof *c.run_rank);
        if (!needed || !cost || !bed_rank || !c.run_rank) {
            st = idm_fail(IDM_ERR_MEMORY, "out of memory");
        } else {
            for (int k = 0; k < nr; k++) {
                todo[k] = c.action[k] >= ACT_RUN;
                needed[plan->runs[k].bed] |= todo[k];
                cost[nb + k] = plan->runs[k].cost;
            }
            for (int i = 0; i < nb; i++)
                cost[i] = needed[i] && !had[i] ? plan->beds[i].cost : 0.0;
            if (!idm__sweep_deal(cost, needed, nb, c.size, bed_rank, NULL) ||
                !idm__sweep_deal(cost + nb, todo, nr, c.size, c.run_rank, NULL)) {
                st = idm_fail(IDM_ERR_MEMORY, "out of memory");
            } else {
                for (int i = 0; i < nb; i++)
                    if (bed_rank[i] == c.rank)
                        (void)idm__sweep_do_bed(&c, i); /* a stop request stops it at a checkpoint */
            }
        }
        free(needed);
        free(cost);
        free(bed_rank);
    }
    if (st == IDM_OK)
        st = comm_barrier(&c);

    /* runs */
    c.t_runs = idm_clock_seconds();
    if (st == IDM_OK && !interrupted && n_todo > 0) {
        if (c.size == 1 && workers > 1 && !o->spawn)
            idm__sweep_logf(&c, "no way to start worker processes was given: the runs are made in this process");
        if (c.size == 1 && workers > 1 && o->spawn) {
            idm_status ws = run_workers(&c, workers < n_todo ? workers : n_todo);
            if (ws == IDM_ERR_INTERRUPTED)
                interrupted = true;
            else if (ws != IDM_OK)
                st = ws;
            idm__sweep_clear_claims(&c);
            /* the workers' beds: their outcomes are in the file system */
            for (int i = 0; i < plan->n_beds; i++) {
                char p[4096], f[4096], name[96];
                snprintf(name, sizeof name, "bed-%s", plan->beds[i].tag);
                idm__sweep_bed_path(plan, i, c.dir, p, sizeof p);
                idm__sweep_path(f, sizeof f, &c, "beds", name, ".failed");
                if (idm__sweep_exists(f))
                    c.bed_state[i] = 3;
                else if (idm__sweep_exists(p))
                    c.bed_state[i] = had[i] ? 1 : 2;
            }
        } else {
            if (worker_loop(&c, false) == 3)
                interrupted = true;
        }
    }
    if (idm__sweep_stop_now(&c))
        interrupted = true;

    /* outcomes: from this process's own runs, then the file system (workers) */
    for (int k = 0; k < n_runs; k++) {
        if (c.action[k] < ACT_RUN || c.outcome[k] != OUT_UNKNOWN)
            continue;
        if (c.size > 1 && k % c.size != c.rank)
            continue;
        const idm__folder_state state = idm__sweep_run_state(&c, k);
        c.outcome[k] = state == IDM__RUN_FINISHED ? OUT_DONE : state == IDM__RUN_FAILED ? OUT_FAILED : OUT_PENDING;
    }
    /* rank 0 gathers: outcome of every run, bed states, interruption */
    for (int k = 0; k < n_runs; k++)
        codes[k] = c.action[k] >= ACT_RUN && (c.size == 1 || k % c.size == c.rank) ? c.outcome[k] : 0;
    for (int i = 0; i < plan->n_beds; i++)
        codes[n_runs + i] = c.bed_state[i];
    codes[n_runs + plan->n_beds] = interrupted ? 1 : 0;
    if (st == IDM_OK)
        st = comm_max(&c, codes, n_runs + plan->n_beds + 1);
    if (st == IDM_OK) {
        for (int k = 0; k < n_runs; k++)
            if (c.action[k] >= ACT_RUN)
                c.outcome[k] = codes[k] ? codes[k] : OUT_PENDING;
        for (int i = 0; i < plan->n_beds; i++)
            c.bed_state[i] = codes[n_runs + i];
        interrupted = codes[n_runs + plan->n_beds] != 0;
    }
    /* a bed nobody needed this time existed already */
    for (int i = 0; i < plan->n_beds; i++)
        if (c.bed_state[i] == 0) {
            char p[4096];
            idm__sweep_bed_path(plan, i, c.dir, p, sizeof p);
            c.bed_state[i] = idm__sweep_exists(p) ? 1 : 0;
        }

    rep->runs = n_runs;
    for (int k = 0; k < n_runs; k++) {
        switch (c.outcome[k]) {
        case OUT_DONE: rep->done++; break;
        case OUT_FAILED: rep->failed++; break;
        default: rep->pending++; break;
        }
        bool finished = c.outcome[k] == OUT_DONE || c.outcome[k] == OUT_FAILED;
        switch (c.action[k]) {
        case ACT_SKIP_DONE: rep->skipped_done++; break;
        case ACT_SKIP_FAILED: rep->skipped_failed++; break;
        case ACT_RESUME: rep->resumed += finished; break;
        case ACT_RERUN: rep->rerun_damaged += finished; rep->ran += finished; break; /* a rerun is a run */
        case ACT_RUN:
        case ACT_RETRY: rep->ran += finished; break;
        default: break;
        }
    }
    for (int i = 0; i < plan->n_beds; i++) {
        rep->beds_reused += c.bed_state[i] == 1;
        rep->beds_prepared += c.bed_state[i] == 2;
        rep->beds_failed += c.bed_state[i] == 3;
    }
    rep->interrupted = interrupted;
    rep->wall_seconds = idm_clock_seconds() - c.t_start;
    if (c.rank == 0 && st == IDM_OK) {
        bool written;
        st = idm__sweep_write_json(&c, rep, workers, &written);
        idm__sweep_logf(&c, "finished in %.1f s: %d done, %d failed, %d pending of %d runs (this time: %d ran (%d over a damaged "
                  "summary), %d resumed, %d "
                  "skipped done, %d skipped failed); beds: %d prepared, %d reused, %d failed; %s/sweep.json%s",
              rep->wall_seconds, rep->done, rep->failed, rep->pending, rep->runs, rep->ran, rep->rerun_damaged, rep->resumed,
              rep->skipped_done, rep->skipped_failed, rep->beds_prepared, rep->beds_reused, rep->beds_failed, c.dir,
              written ? "" : " (unchanged: nothing to record)");
    }
    if (locked) {
        char p[2200];
        snprintf(p, sizeof p, "%s/claims", c.dir);
        rmdir(p); /* if empty */
        idm__sweep_drop_lock(&c);
    }
    free(c.action);
    free(c.outcome);
    free(c.bed_state);
    free(c.bed_known);
    free(c.order);
    free(c.run_rank);
    free(had);
    free(codes);
    if (st == IDM_OK && interrupted)
        st = idm_fail(IDM_ERR_INTERRUPTED, "sweep interrupted: runs in progress were checkpointed; run the same "
                                           "command again to continue");
    return st;
}
