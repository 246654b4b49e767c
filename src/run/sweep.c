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
 *  - local workers: fork() N processes; each walks the same deterministic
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
#include <signal.h>
#include <stdarg.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <sys/types.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

#include "impactdem/bed.h"
#include "impactdem/impact.h"
#include "impactdem/prepare.h"
#include "impactdem/version.h"
#include "io/io_internal.h"
#include "run/run_folder.h"
#include "run/sweep_internal.h"
#include "util/clock.h"

enum { ACT_NONE = 0, ACT_SKIP_DONE = 1, ACT_SKIP_FAILED = 2, ACT_RUN = 3, ACT_RESUME = 4, ACT_RETRY = 5, ACT_RERUN = 6 };
enum { OUT_UNKNOWN = 0, OUT_DONE = 1, OUT_FAILED = 2, OUT_PENDING = 3 };
static const char *ACTION_NAMES[] = {"none",    "skipped (done)", "skipped (failed)",       "ran",
                                     "resumed", "retried",        "rerun (summary damaged)"};
static const char *OUTCOME_NAMES[] = {"unknown", "done", "failed", "pending"};

static volatile sig_atomic_t sweep_signal = 0;

static void on_sweep_signal(int sig)
{
    sweep_signal = sig;
}

typedef struct exec_ctx {
    const idm_sweep_plan *plan;
    const idm_sweep_options *o;
    int rank, size;
    int threads;
    char dir[2048];
    int *action;  /* per run */
    int *outcome; /* per run */
    int *bed_state; /* per bed: 0 unknown, 1 reused, 2 prepared, 3 failed */
    bool *bed_known; /* per bed: checked or prepared (by this or another worker) */
    int *order;     /* execution order of the runs (local sweeps: bed by bed) */
    int *run_rank;  /* MPI: the rank each run is dealt to (idm__sweep_deal) */
    const bool *bed_at_start; /* per bed: its file existed when the sweep began */
    double t_start, t_runs;
    double cost_done;   /* estimated particle-steps of the runs finished here */
    int finished_here;
    int parallel;       /* runs going on at once in this process's view (the ETA) */
    double live_ns;     /* one process: the run going on's ns per particle-step
                         * over the last progress interval (0: not yet known) */
    /* the bed a worker has in memory */
    int loaded_bed;
    idm_bed bed;
} exec_ctx;

/* ------------------------------------------------------------ helpers */

static void path_of(char *out, size_t size, const exec_ctx *c, const char *sub, const char *name, const char *file)
{
    snprintf(out, size, "%s/%s/%s%s", c->dir, sub, name, file);
}

static bool exists(const char *path)
{
    struct stat sb;
    return stat(path, &sb) == 0;
}

static bool run_has(const exec_ctx *c, int k, const char *file)
{
    char p[4096];
    path_of(p, sizeof p, c, "runs", c->plan->runs[k].name, file);
    return exists(p);
}

/* The state of run k's folder (run/run_folder.h); `why` may be NULL. */
static idm__folder_state run_state_why(const exec_ctx *c, int k, char *why, size_t size)
{
    char p[4096];
    path_of(p, sizeof p, c, "runs", c->plan->runs[k].name, "");
    return idm__run_folder_state(p, why, size);
}

static idm__folder_state run_state(const exec_ctx *c, int k)
{
    return run_state_why(c, k, NULL, 0);
}

static idm_status make_dir(const char *dir)
{
    if (mkdir(dir, 0777) != 0 && errno != EEXIST)
        return idm_fail(IDM_ERR_IO, "cannot create folder '%s': %s", dir, strerror(errno));
    struct stat sb;
    if (stat(dir, &sb) != 0 || !S_ISDIR(sb.st_mode))
        return idm_fail(IDM_ERR_IO, "'%s' exists and is not a folder", dir);
    return IDM_OK;
}

static void logf_(const exec_ctx *c, const char *fmt, ...) __attribute__((format(printf, 2, 3)));
static void logf_(const exec_ctx *c, const char *fmt, ...)
{
    if (c->o->quiet)
        return;
    char line[2048];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(line, sizeof line, fmt, ap);
    va_end(ap);
    /* one write per line: lines of several workers do not mix */
    char out[2100];
    int n = c->size > 1 ? snprintf(out, sizeof out, "[sweep rank %d] %s\n", c->rank, line)
                        : snprintf(out, sizeof out, "[sweep] %s\n", line);
    if (n > 0)
        (void)!write(STDERR_FILENO, out, (size_t)(n < (int)sizeof out ? n : (int)sizeof out - 1));
}

char *idm__sweep_read_text(const char *path)
{
    FILE *f = idm__input_fopen(path, "file");
    if (!f)
        return NULL;
    char *buf = NULL;
    size_t len = 0, cap = 0;
    char chunk[4096];
    size_t got;
    while ((got = fread(chunk, 1, sizeof chunk, f)) > 0) {
        if (len + got + 1 > cap) {
            size_t nc = cap ? 2 * cap : 8192;
            while (nc < len + got + 1)
                nc *= 2;
            char *b = realloc(buf, nc);
            if (!b) {
                free(buf);
                fclose(f);
                return NULL;
            }
            buf = b;
            cap = nc;
        }
        memcpy(buf + len, chunk, got);
        len += got;
    }
    fclose(f);
    if (!buf)
        buf = calloc(1, 1);
    else
        buf[len] = '\0';
    return buf;
}

cJSON *idm__sweep_read_json(const char *path)
{
    char *t = idm__sweep_read_text(path);
    if (!t)
        return NULL;
    cJSON *j = cJSON_Parse(t);
    free(t);
    return j;
}


static void iso_now(char *out, size_t size)
{
    time_t t = time(NULL);
    struct tm tm;
    gmtime_r(&t, &tm);
    strftime(out, size, "%Y-%m-%dT%H:%M:%SZ", &tm);
}

/* Claim an item for this worker: true if it was free. */
static bool claim(const exec_ctx *c, const char *item)
{
    char p[4096];
    snprintf(p, sizeof p, "%s/claims/%s", c->dir, item);
    int fd = open(p, O_CREAT | O_EXCL | O_WRONLY, 0666);
    if (fd < 0)
        return false;
    char buf[32];
    int n = snprintf(buf, sizeof buf, "%ld\n", (long)getpid());
    (void)!write(fd, buf, (size_t)n);
    close(fd);
    return true;
}

static void clear_claims(const exec_ctx *c)
{
    /* claim names are the plan's bed tags and run names: remove those */
    char p[4096];
    for (int i = 0; i < c->plan->n_beds; i++) {
        snprintf(p, sizeof p, "%s/claims/bed-%s", c->dir, c->plan->beds[i].tag);
        remove(p);
        snprintf(p, sizeof p, "%s/claims/bed-%s.ready", c->dir, c->plan->beds[i].tag);
        remove(p);
    }
    for (int k = 0; k < c->plan->n_runs; k++) {
        snprintf(p, sizeof p, "%s/claims/run-%s", c->dir, c->plan->runs[k].name);
        remove(p);
    }
}

static long claim_owner(const exec_ctx *c, const char *item)
{
    char p[4096];
    snprintf(p, sizeof p, "%s/claims/%s", c->dir, item);
    FILE *f = fopen(p, "r");
    if (!f)
        return -1;
    long pid = -1;
    if (fscanf(f, "%ld", &pid) != 1)
        pid = -1;
    fclose(f);
    return pid;
}

/* ---------------------------------------------------------------- lock */

static idm_status take_lock(const exec_ctx *c)
{
    char p[4096], host[256] = "";
    snprintf(p, sizeof p, "%s/sweep.lock", c->dir);
    gethostname(host, sizeof host - 1);
    for (int attempt = 0; attempt < 2; attempt++) {
        int fd = open(p, O_CREAT | O_EXCL | O_WRONLY, 0666);
        if (fd >= 0) {
            char buf[400];
            int n = snprintf(buf, sizeof buf, "%ld %s\n", (long)getpid(), host);
            (void)!write(fd, buf, (size_t)n);
            close(fd);
            return IDM_OK;
        }
        if (errno != EEXIST)
            return idm_fail(IDM_ERR_IO, "cannot create '%s': %s", p, strerror(errno));
        long pid = -1;
        char other[256] = "";
        FILE *f = fopen(p, "r");
        if (f) {
            if (fscanf(f, "%ld %255s", &pid, other) < 1)
                pid = -1;
            fclose(f);
        }
        bool stale = pid > 0 && strcmp(other, host) == 0 && kill((pid_t)pid, 0) != 0 && errno == ESRCH;
        if (!stale)
            return idm_fail(IDM_ERR_IO, "another sweep (pid %ld on %s) is using '%s'; if it is not running, remove '%s'",
                            pid, other[0] ? other : "?", c->dir, p);
        remove(p);
    }
    return idm_fail(IDM_ERR_IO, "cannot take the lock '%s'", p);
}

static void drop_lock(const exec_ctx *c)
{
    char p[4096];
    snprintf(p, sizeof p, "%s/sweep.lock", c->dir);
    remove(p);
}

/* ---------------------------------------------------------------- beds */

static void bed_params(const exec_ctx *c, const idm_sweep_bed *b, idm_params *p)
{
    *p = c->plan->params;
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

static double progress_interval(const exec_ctx *c);

/* A bed's preparation in one process: a line every --progress-every
 * seconds (a big bed takes tens of minutes, with no run to report on). */
typedef struct bed_progress {
    const exec_ctx *c;
    const idm_sweep_bed *b;
    double last_print;
} bed_progress;

/* A signal stops a bed's preparation as it stops a run: at its
 * checkpoint, from which the next invocation goes on. */
static bool prepare_go_on(void *user, const idm_prepare_progress *progress)
{
    bed_progress *bp = user;
    const double now = idm_clock_seconds();
    if (bp && progress && now - bp->last_print >= progress_interval(bp->c)) {
        bp->last_print = now;
        logf_(bp->c, "bed %s: %s, %.3g s simulated in %.3g of the %.3g steps the plan expects, fastest grain %.3g m/s",
              bp->b->tag, progress->stage, progress->sim_time, (double)progress->steps,
              bp->b->grains > 0 ? bp->b->cost / bp->b->grains : NAN, progress->max_speed);
    }
    return !sweep_signal;
}

/* Prepare (or check) bed i; the outcome goes to c->bed_state[i]. Returns
 * false when a signal stopped the preparation (bed_state stays unknown).
 * A bed the plan names is only checked, never prepared. */
static bool do_bed(exec_ctx *c, int i)
{
    const idm_sweep_bed *b = &c->plan->beds[i];
    char name[96], path[4096], failed[4096], checkpoint[4096];
    snprintf(name, sizeof name, "bed-%s", b->tag);
    idm__sweep_bed_path(c->plan, i, c->dir, path, sizeof path);
    path_of(failed, sizeof failed, c, "beds", name, ".failed");
    path_of(checkpoint, sizeof checkpoint, c, "beds", name, IDM_SWEEP_BED_CHECKPOINT_SUFFIX);
    if (exists(path) || b->file) {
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
            logf_(c, "bed %s: %s", b->tag, why);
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
    logf_(c, "bed %s: %s %d grains in %.4g x %.4g mm", b->tag, exists(checkpoint) ? "resuming the preparation of" : "preparing",
          b->grains, 1e3 * b->width, 1e3 * b->height);
    double t0 = idm_clock_seconds();
    idm_bed bed;
    bed_progress bp = {c, b, t0};
    idm_status st = idm_bed_prepare_resumable(&p, b->width, b->grains, checkpoint, &bed, prepare_go_on,
                                              c->size == 1 && c->parallel <= 1 ? &bp : NULL);
    if (st == IDM_ERR_INTERRUPTED) {
        logf_(c, "bed %s: preparation stopped by a signal after %.1f s: %s", b->tag, idm_clock_seconds() - t0,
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
        snprintf(text, sizeof text, "preparation of %s failed: %s: %s\n", path, idm_status_name(st), idm_last_error());
        write_text_atomic(failed, text);
        logf_(c, "bed %s: FAILED: %s", b->tag, idm_last_error());
        c->bed_state[i] = 3;
        return true;
    }
    logf_(c, "bed %s: prepared in %.1f s", b->tag, idm_clock_seconds() - t0);
    c->bed_state[i] = 2;
    return true;
}

/* ---------------------------------------------------------------- runs */

static void write_run_failure(const exec_ctx *c, int k, const char *bed_path, idm_status st, const char *reason)
{
    const idm_sweep_run *r = &c->plan->runs[k];
    char p[4096];
    path_of(p, sizeof p, c, "runs", r->name, "/failed.json");
    cJSON *j = cJSON_CreateObject();
    cJSON_AddStringToObject(j, "error", idm_status_name(st));
    cJSON_AddStringToObject(j, "reason", reason);
    cJSON_AddNumberToObject(j, "d", r->d);
    cJSON_AddNumberToObject(j, "rho_ratio", r->rho_ratio);
    cJSON_AddNumberToObject(j, "v_i_requested", r->vi);
    cJSON_AddNumberToObject(j, "x0_fraction", r->x0);
    cJSON_AddNumberToObject(j, "seed", (double)r->seed);
    cJSON_AddStringToObject(j, "bed_file", bed_path);
    cJSON_AddStringToObject(j, "recorded_by", "impactdem sweep");
    cJSON_AddStringToObject(j, "program_version", IDM_VERSION_STRING);
    cJSON_AddStringToObject(j, "program_commit", idm_source_commit);
    idm__write_json(p, j, "failure record");
    cJSON_Delete(j);
}

static double remaining_cost(const exec_ctx *c)
{
    double s = 0;
    for (int k = 0; k < c->plan->n_runs; k++)
        if (c->action[k] >= ACT_RUN && c->outcome[k] == OUT_UNKNOWN)
            s += c->plan->runs[k].cost;
    return s;
}

static bool bed_file_exists(const exec_ctx *c, int b)
{
    char p[4096];
    idm__sweep_bed_path(c->plan, b, c->dir, p, sizeof p);
    return exists(p);
}

/* The largest part of a run in progress the ETA counts as done: a run may
 * go on past the simulated time the plan expects of it. */
#define RUNNING_PART_MAX 0.9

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
        if (bed_file_exists(c, b)) {
            *done += c->plan->beds[b].cost;
            continue;
        }
        for (int k = 0; k < c->plan->n_runs; k++)
            if (c->plan->runs[k].bed == b && c->action[k] >= ACT_RUN && !run_has(c, k, "/summary.json") &&
                !run_has(c, k, "/failed.json")) {
                *todo += c->plan->beds[b].cost;
                break;
            }
    }
}

/* room for the ETA's text with its notes and a run's name */
#define ETA_TEXT_SIZE 256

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
static void eta_text(const exec_ctx *c, double remaining, const char *past, char *out, size_t size)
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

static void count_progress(exec_ctx *c, bool from_disk, int *done, int *failed, int *running, int *remaining);

/* --progress-every: how often a progress line comes during runs, at least */
static double progress_interval(const exec_ctx *c)
{
    return c->o->progress_seconds > 0 ? c->o->progress_seconds : 300.0;
}

/* A sweep in one process prints its progress line during a run too (no
 * parent does it for it), the run counted by the part of its simulated
 * time done, as the parent of local workers counts it. */
typedef struct row_progress {
    exec_ctx *c;
    int k;
    double last_print;
    double t0, wall0; /* the row the run's present speed is measured from */
    double grains, dt;
} row_progress;

/* The run's speed over the last progress interval is used for the ETA once
 * that spans this long (the first steps hold the load and the first build) */
#define LIVE_MIN_SECONDS 60.0

double idm__sweep_live_ns(double grains, double dt, double t0, double wall0, double t, double wall)
{
    const double steps = (t - t0) / dt;
    return grains > 0 && dt > 0 && steps >= 1 && wall > wall0 ? (wall - wall0) * 1e9 / (grains * steps) : 0.0;
}

static void progress_during_run(void *ctx, double t)
{
    row_progress *rp = ctx;
    const double now = idm_clock_seconds();
    if (rp->wall0 < 0) {
        rp->t0 = t;
        rp->wall0 = now;
    }
    if (now - rp->last_print < progress_interval(rp->c))
        return;
    rp->last_print = now;
    exec_ctx *c = rp->c;
    if (now - rp->wall0 >= fmin(LIVE_MIN_SECONDS, progress_interval(c))) {
        /* over the last interval only: a pause (SIGSTOP) or a slow spell of
         * the host leaves the ETA with the next interval */
        c->live_ns = idm__sweep_live_ns(rp->grains, rp->dt, rp->t0, rp->wall0, t, now);
        rp->t0 = t;
        rp->wall0 = now;
    }
    const idm_sweep_run *r = &c->plan->runs[rp->k];
    int d, f, running, rem;
    count_progress(c, false, &d, &f, &running, &rem);
    const double part = r->sim_time > 0 && t > 0 ? fmin(t / r->sim_time, RUNNING_PART_MAX) : 0.0;
    char eta[ETA_TEXT_SIZE];
    eta_text(c, remaining_cost(c) - r->cost * part, part >= RUNNING_PART_MAX ? r->name : NULL, eta, sizeof eta);
    logf_(c, "%d done, %d failed, 1 running (%s at t = %.3g s), %d remaining, %s", d, f, r->name, t,
          rem > 0 ? rem - 1 : 0, eta);
}

/* One run, in this process. Returns its outcome; *stop is set if interrupted. */
static int do_run(exec_ctx *c, int k, bool *stop)
{
    const idm_sweep_plan *plan = c->plan;
    const idm_sweep_run *r = &plan->runs[k];
    const idm_sweep_bed *b = &plan->beds[r->bed];
    char dir[4096], bed_path[4096], name[96];
    path_of(dir, sizeof dir, c, "runs", r->name, "");
    snprintf(name, sizeof name, "bed-%s", b->tag);
    idm__sweep_bed_path(plan, r->bed, c->dir, bed_path, sizeof bed_path);
    if (make_dir(dir) != IDM_OK) {
        logf_(c, "run %s: %s", r->name, idm_last_error());
        return OUT_PENDING;
    }
    if (c->loaded_bed != r->bed) {
        if (c->loaded_bed >= 0)
            idm_bed_free(&c->bed);
        c->loaded_bed = -1;
        char failed[4096];
        path_of(failed, sizeof failed, c, "beds", name, ".failed");
        idm_status st = IDM_OK;
        char reason[1400];
        if (!exists(bed_path)) {
            char *why = idm__sweep_read_text(failed);
            if (why && why[0] && why[strlen(why) - 1] == '\n')
                why[strlen(why) - 1] = '\0';
            snprintf(reason, sizeof reason, "no bed: %s", why ? why : "the bed file is missing");
            free(why);
            st = IDM_ERR_IO;
        } else if ((st = idm_bed_load(&c->bed, bed_path)) != IDM_OK) {
            snprintf(reason, sizeof reason, "%s", idm_last_error());
        } else if (exists(failed)) {
            char *why = idm__sweep_read_text(failed);
            snprintf(reason, sizeof reason, "%s", why ? why : "the bed was refused");
            free(why);
            idm_bed_free(&c->bed);
            st = IDM_ERR_CONFIG;
        }
        if (st != IDM_OK) {
            write_run_failure(c, k, bed_path, st, reason);
            logf_(c, "run %s: FAILED: %s", r->name, reason);
            return OUT_FAILED;
        }
        c->loaded_bed = r->bed;
    }
    idm_params p = plan->params;
    p.impact.diameter = r->d;
    p.impact.density_ratio = r->rho_ratio;
    p.impact.impact_speed = r->vi;
    p.impact.x0 = r->x0;
    /* the bed's geometry as it records it (checked: idm__sweep_bed_refused) */
    p.bed.seed = r->seed;
    p.bed.width = c->bed.params.bed.width;
    p.bed.height = c->bed.params.bed.height;
    p.bed.grains = c->bed.params.bed.grains;
    if (c->threads > 0)
        p.integration.threads = c->threads;
    if (c->action[k] == ACT_RERUN) { /* the damaged summary is kept aside, not overwritten */
        char why[1200], summary[4200], aside[4200];
        if (run_state_why(c, k, why, sizeof why) == IDM__RUN_DAMAGED) {
            snprintf(summary, sizeof summary, "%s/summary.json", dir);
            snprintf(aside, sizeof aside, "%s/summary.damaged.json", dir);
            if (rename(summary, aside) == 0)
                logf_(c, "run %s: %s: kept as summary.damaged.json, running it again", r->name, why);
        }
    }
    /* the sweep decides from the folder's state (above): a run it starts
     * afresh replaces what an earlier, unfinished attempt left */
    idm_impact_options io = {.out_dir = dir, .bed_path = bed_path, .quiet = true,
                             .resume = c->action[k] == ACT_RESUME, .overwrite = c->action[k] != ACT_RESUME,
                             .png = false, .dump = false};
    row_progress rp = {c, k, idm_clock_seconds(), 0.0, -1.0, c->bed.n, p.integration.dt};
    if (c->size == 1 && c->parallel <= 1) { /* one process: no parent prints for it */
        io.on_row = progress_during_run;
        io.on_row_ctx = &rp;
    }
    idm_impact_result res;
    double t0 = idm_clock_seconds();
    idm_status st = idm_impact_run(&p, &c->bed, &io, &res);
    char failed_path[4096];
    path_of(failed_path, sizeof failed_path, c, "runs", r->name, "/failed.json");
    if (io.resume && st != IDM_OK && st != IDM_ERR_INTERRUPTED && !exists(failed_path)) {
        /* the checkpoint could not be used: the run is deterministic, start it again */
        logf_(c, "run %s: cannot resume (%s); starting it again", r->name, idm_last_error());
        io.resume = false;
        io.overwrite = true;
        st = idm_impact_run(&p, &c->bed, &io, &res);
    }
    if (st == IDM_ERR_INTERRUPTED) {
        logf_(c, "run %s: interrupted after a checkpoint", r->name);
        *stop = true;
        return OUT_PENDING;
    }
    c->cost_done += r->cost;
    c->finished_here++;
    if (st != IDM_OK) {
        char msg[1024];
        snprintf(msg, sizeof msg, "%s", idm_last_error());
        if (!exists(failed_path))
            write_run_failure(c, k, bed_path, st, msg);
        logf_(c, "run %s: FAILED (%s): %s", r->name, idm_status_name(st), msg);
        return OUT_FAILED;
    }
    logf_(c, "run %s: delta = %.4g mm (%.3g d), t_s = %.4g ms, %.1f s wall%s", r->name, 1e3 * res.delta,
          res.delta / r->d, 1e3 * res.t_s, idm_clock_seconds() - t0,
          res.touched_floor ? " (warning: reached the floor)" : "");
    return OUT_DONE;
}

static void progress_line(exec_ctx *c, int done, int failed, int running, int remaining)
{
    char eta[ETA_TEXT_SIZE];
    eta_text(c, remaining_cost(c), NULL, eta, sizeof eta);
    logf_(c, "%d done, %d failed, %d running, %d remaining, %s", done, failed, running, remaining, eta);
}

/* Counts over the runs this invocation executes (action >= ACT_RUN). */
static void count_progress(exec_ctx *c, bool from_disk, int *done, int *failed, int *running, int *remaining)
{
    *done = *failed = *running = *remaining = 0;
    for (int k = 0; k < c->plan->n_runs; k++) {
        if (c->action[k] < ACT_RUN)
            continue;
        int out = c->outcome[k];
        if (from_disk && out == OUT_UNKNOWN) {
            char item[IDM_SWEEP_NAME_SIZE + 8];
            snprintf(item, sizeof item, "run-%s", c->plan->runs[k].name);
            if (run_has(c, k, "/summary.json"))
                out = OUT_DONE;
            else if (c->action[k] != ACT_RETRY && run_has(c, k, "/failed.json"))
                out = OUT_FAILED;
            else if (claim_owner(c, item) > 0)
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
    if (!claims || claim(c, item)) {
        if (!do_bed(c, b))
            return false; /* stopped by a signal: not ready, and the worker stops */
        c->bed_known[b] = true;
        if (claims) {
            FILE *f = fopen(ready, "w");
            if (f)
                fclose(f);
        }
        return true;
    }
    if (exists(ready)) {
        c->bed_known[b] = true;
        return true;
    }
    long owner = claim_owner(c, item);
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
            if (sweep_signal) {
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
            if (claims && !claim(c, item))
                continue;
            if (sweep_signal) {
                stop = true;
                break;
            }
            c->outcome[k] = do_run(c, k, &stop);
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
                count_progress(c, false, &d, &f, &r, &rem);
                if (c->size > 1) {
                    int mine = 0;
                    double rem_cost = 0;
                    for (int j = k + 1; j < c->plan->n_runs; j++)
                        if (c->action[j] >= ACT_RUN && c->run_rank[j] == c->rank) {
                            mine++;
                            rem_cost += c->plan->runs[j].cost;
                        }
                    char eta[ETA_TEXT_SIZE];
                    eta_text(c, rem_cost, NULL, eta, sizeof eta);
                    logf_(c, "this rank: %d done, %d failed, %d remaining, %s", done, failed, mine, eta);
                } else {
                    progress_line(c, d, f, 0, rem);
                }
            }
            q = next_q;
        }
        /* another worker is preparing a bed that runs left here need */
        if (!waiting || stop || sweep_signal)
            break;
        struct timespec ts = {1, 0};
        nanosleep(&ts, NULL);
    }
    if (c->loaded_bed >= 0) {
        idm_bed_free(&c->bed);
        c->loaded_bed = -1;
    }
    return stop || sweep_signal ? 3 : 0;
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

/* Fork n workers for the runs and wait for them, printing progress. */
static idm_status run_workers(exec_ctx *c, int n)
{
    c->parallel = n;
    pid_t *pids = calloc((size_t)n, sizeof *pids);
    if (!pids)
        return idm_fail(IDM_ERR_MEMORY, "out of memory for the workers");
    fflush(NULL);
    int started = 0;
    for (int w = 0; w < n; w++) {
        pid_t pid = fork();
        if (pid < 0) {
            logf_(c, "cannot fork worker %d: %s", w, strerror(errno));
            break;
        }
        if (pid == 0) {
            int code = worker_loop(c, true);
            fflush(NULL);
            _exit(code);
        }
        pids[started++] = pid;
    }
    if (started == 0) {
        free(pids);
        return idm_fail(IDM_ERR_IO, "cannot start any worker process: %s", strerror(errno));
    }
    int alive = started;
    double last_print = 0;
    int last[4] = {-1, -1, -1, -1};
    bool forwarded = false, interrupted = false;
    while (alive > 0) {
        int status;
        pid_t pid = waitpid(-1, &status, WNOHANG);
        if (pid > 0) {
            for (int w = 0; w < started; w++)
                if (pids[w] == pid) {
                    pids[w] = 0;
                    alive--;
                }
            if (WIFEXITED(status) && WEXITSTATUS(status) == 3)
                interrupted = true;
            if (WIFSIGNALED(status) || (WIFEXITED(status) && WEXITSTATUS(status) != 0 && WEXITSTATUS(status) != 3)) {
                /* a crashed worker: the run it held is recorded as failed */
                for (int k = 0; k < c->plan->n_runs; k++) {
                    char item[IDM_SWEEP_NAME_SIZE + 8];
                    snprintf(item, sizeof item, "run-%s", c->plan->runs[k].name);
                    if (c->action[k] >= ACT_RUN && claim_owner(c, item) == (long)pid &&
                        !run_has(c, k, "/summary.json")) {
                        char why[200];
                        snprintf(why, sizeof why, "worker process %ld died (%s %d) during this run", (long)pid,
                                 WIFSIGNALED(status) ? "signal" : "exit code",
                                 WIFSIGNALED(status) ? WTERMSIG(status) : WEXITSTATUS(status));
                        write_run_failure(c, k, "", IDM_ERR_UNSTABLE, why);
                        logf_(c, "run %s: FAILED: %s", c->plan->runs[k].name, why);
                    }
                }
                if (WIFSIGNALED(status) && (WTERMSIG(status) == SIGINT || WTERMSIG(status) == SIGTERM))
                    interrupted = true;
            }
            continue;
        }
        if (pid < 0 && errno != EINTR)
            break;
        if (sweep_signal && !forwarded) {
            for (int w = 0; w < started; w++)
                if (pids[w] > 0)
                    kill(pids[w], SIGTERM);
            forwarded = true;
            interrupted = true;
        }
        {
            int v[4];
            count_progress(c, true, &v[0], &v[1], &v[2], &v[3]);
            double now = idm_clock_seconds();
            if ((memcmp(v, last, sizeof v) != 0 && now - last_print > 2.0) || now - last_print > progress_interval(c)) {
                /* the cost finished so far, for the ETA */
                c->cost_done = 0;
                for (int k = 0; k < c->plan->n_runs; k++)
                    if (c->action[k] >= ACT_RUN &&
                        (run_has(c, k, "/summary.json") || (c->action[k] != ACT_RETRY && run_has(c, k, "/failed.json"))))
                        c->cost_done += c->plan->runs[k].cost;
                /* what is left: the runs not finished, less the part of
                 * those running that their series already holds */
                double rem = 0;
                const char *past = NULL;
                for (int k = 0; k < c->plan->n_runs; k++)
                    if (c->action[k] >= ACT_RUN && !run_has(c, k, "/summary.json") &&
                        !(c->action[k] != ACT_RETRY && run_has(c, k, "/failed.json"))) {
                        char series[4096];
                        path_of(series, sizeof series, c, "runs", c->plan->runs[k].name, "/series.csv");
                        const double part = idm__sweep_run_progress(series, c->plan->runs[k].sim_time, RUNNING_PART_MAX);
                        rem += c->plan->runs[k].cost * (1.0 - part);
                        if (part >= RUNNING_PART_MAX)
                            past = c->plan->runs[k].name;
                    }
                char eta[ETA_TEXT_SIZE];
                eta_text(c, rem, past, eta, sizeof eta);
                logf_(c, "%d done, %d failed, %d running, %d remaining, %s", v[0], v[1], v[2], v[3], eta);
                memcpy(last, v, sizeof v);
                last_print = now;
            }
        }
        struct timespec ts = {0, 200 * 1000 * 1000};
        nanosleep(&ts, NULL);
    }
    {
        int v[4];
        count_progress(c, true, &v[0], &v[1], &v[2], &v[3]);
        logf_(c, "%d done, %d failed, %d running, %d remaining", v[0], v[1], v[2], v[3]);
    }
    free(pids);
    return interrupted ? IDM_ERR_INTERRUPTED : IDM_OK;
}

/* --------------------------------------------------------- sweep.json */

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
    path_of(p, sizeof p, c, "runs", r->name, out == OUT_DONE ? "/summary.json" : "/failed.json");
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

static idm_status write_sweep_json(const exec_ctx *c, const idm_sweep_report *rep, int workers)
{
    cJSON *j = cJSON_CreateObject();
    char now[40];
    iso_now(now, sizeof now);
    cJSON_AddStringToObject(j, "plan", c->plan->path);
    cJSON_AddStringToObject(j, "out", c->dir);
    cJSON_AddStringToObject(j, "finished", now);
    cJSON_AddStringToObject(j, "program_version", IDM_VERSION_STRING);
    cJSON_AddStringToObject(j, "program_commit", idm_source_commit);
    cJSON_AddStringToObject(j, "mode", c->size > 1 ? "mpi" : (workers > 1 ? "local workers" : "one process"));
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
    static const char *bed_states[] = {"unknown", "reused", "prepared", "failed"};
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
        cJSON_AddNumberToObject(o, "runs", b->n_runs);
        cJSON_AddNumberToObject(o, "deepest_estimate", b->deepest);
        cJSON_AddStringToObject(o, "status", bed_states[c->bed_state[i]]);
        if (c->bed_state[i] == 3) {
            char p[4096], name[96];
            snprintf(name, sizeof name, "bed-%s", b->tag);
            path_of(p, sizeof p, c, "beds", name, ".failed");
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
    char p[4096];
    snprintf(p, sizeof p, "%s/sweep.json", c->dir);
    idm_status st = idm__write_json(p, j, "sweep record");
    cJSON_Delete(j);
    return st;
}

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
        st = make_dir(c.dir);
        const char *subs[] = {"beds", "runs", "claims"};
        for (int i = 0; st == IDM_OK && i < 3; i++) {
            snprintf(sub, sizeof sub, "%s/%s", c.dir, subs[i]);
            st = make_dir(sub);
        }
        if (st == IDM_OK)
            st = take_lock(&c);
        locked = st == IDM_OK;
        if (locked)
            clear_claims(&c);
    }
    char first_error[1024] = "";
    if (st != IDM_OK)
        snprintf(first_error, sizeof first_error, "%s", idm_last_error());
    int flag = st != IDM_OK ? (int)st : 0;
    if (comm_max(&c, &flag, 1) != IDM_OK && flag == 0)
        flag = IDM_ERR_IO;
    if (flag != 0) {
        if (locked)
            drop_lock(&c);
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
        switch (run_state(&c, k)) {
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
        logf_(&c, "%d runs in '%s': %d done, %d failed%s, %d to run; %d beds; %d %s, %d threads per run", n_runs,
              c.dir, n_done, n_failed, o->retry_failed ? " (to retry)" : "", n_todo, plan->n_beds,
              c.size > 1 ? c.size : workers, c.size > 1 ? "ranks" : "workers", c.threads);

    /* beds: only those some run still needs are prepared; under MPI all of
     * them first (dealt by cost), locally each when its first run comes up
     * (worker_loop) */
    struct sigaction sa, old_int, old_term;
    memset(&sa, 0, sizeof sa);
    sa.sa_handler = on_sweep_signal;
    sweep_signal = 0;
    bool interrupted = false;
    bool *had = calloc((size_t)plan->n_beds, sizeof *had);
    c.bed_known = calloc((size_t)plan->n_beds, sizeof *c.bed_known);
    c.order = run_order(plan, c.size == 1);
    if (!had || !c.bed_known || !c.order)
        st = idm_fail(IDM_ERR_MEMORY, "out of memory");
    for (int i = 0; st == IDM_OK && i < plan->n_beds; i++)
        had[i] = bed_file_exists(&c, i);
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
                        (void)do_bed(&c, i); /* no handler yet under MPI: a signal ends the rank */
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
        sigaction(SIGINT, &sa, &old_int);
        sigaction(SIGTERM, &sa, &old_term);
        if (c.size == 1 && workers > 1) {
            idm_status ws = run_workers(&c, workers < n_todo ? workers : n_todo);
            if (ws == IDM_ERR_INTERRUPTED)
                interrupted = true;
            else if (ws != IDM_OK)
                st = ws;
            clear_claims(&c);
            /* the workers' beds: their outcomes are in the file system */
            for (int i = 0; i < plan->n_beds; i++) {
                char p[4096], f[4096], name[96];
                snprintf(name, sizeof name, "bed-%s", plan->beds[i].tag);
                idm__sweep_bed_path(plan, i, c.dir, p, sizeof p);
                path_of(f, sizeof f, &c, "beds", name, ".failed");
                if (exists(f))
                    c.bed_state[i] = 3;
                else if (exists(p))
                    c.bed_state[i] = had[i] ? 1 : 2;
            }
        } else {
            if (worker_loop(&c, false) == 3)
                interrupted = true;
        }
        sigaction(SIGINT, &old_int, NULL);
        sigaction(SIGTERM, &old_term, NULL);
    }
    if (sweep_signal)
        interrupted = true;

    /* outcomes: from this process's own runs, then the file system (workers) */
    for (int k = 0; k < n_runs; k++) {
        if (c.action[k] < ACT_RUN || c.outcome[k] != OUT_UNKNOWN)
            continue;
        if (c.size > 1 && k % c.size != c.rank)
            continue;
        const idm__folder_state state = run_state(&c, k);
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
            c.bed_state[i] = exists(p) ? 1 : 0;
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
        st = write_sweep_json(&c, rep, workers);
        logf_(&c, "finished in %.1f s: %d done, %d failed, %d pending of %d runs (this time: %d ran (%d over a damaged "
                  "summary), %d resumed, %d "
                  "skipped done, %d skipped failed); beds: %d prepared, %d reused, %d failed; %s/sweep.json",
              rep->wall_seconds, rep->done, rep->failed, rep->pending, rep->runs, rep->ran, rep->rerun_damaged, rep->resumed,
              rep->skipped_done, rep->skipped_failed, rep->beds_prepared, rep->beds_reused, rep->beds_failed, c.dir);
    }
    if (locked) {
        char p[2200];
        snprintf(p, sizeof p, "%s/claims", c.dir);
        rmdir(p); /* if empty */
        drop_lock(&c);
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
