/* A sweep's folder (sweep_exec.h): its paths and run states, the claims by
 * which local workers share the work, the lock that keeps a second sweep
 * out, and the log. */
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

/* The program's stop request (a signal, behind o->stop_requested). */
bool idm__sweep_stop_now(const exec_ctx *c)
{
    return c->o->stop_requested && c->o->stop_requested(c->o->stop_ctx);
}

void idm__sweep_path(char *out, size_t size, const exec_ctx *c, const char *sub, const char *name, const char *file)
{
    snprintf(out, size, "%s/%s/%s%s", c->dir, sub, name, file);
}

bool idm__sweep_exists(const char *path)
{
    struct stat sb;
    return stat(path, &sb) == 0;
}

bool idm__sweep_run_has(const exec_ctx *c, int k, const char *file)
{
    char p[4096];
    idm__sweep_path(p, sizeof p, c, "runs", c->plan->runs[k].name, file);
    return idm__sweep_exists(p);
}

/* The state of run k's folder (run/run_folder.h); `why` may be NULL. */
idm__folder_state idm__sweep_run_state_why(const exec_ctx *c, int k, char *why, size_t size)
{
    char p[4096];
    idm__sweep_path(p, sizeof p, c, "runs", c->plan->runs[k].name, "");
    return idm__run_folder_state(p, why, size);
}

idm__folder_state idm__sweep_run_state(const exec_ctx *c, int k)
{
    return idm__sweep_run_state_why(c, k, NULL, 0);
}

void idm__sweep_logf(const exec_ctx *c, const char *fmt, ...)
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
    char *text = NULL; /* the input rule's reader: one copy of the loop (a sweep's files are small) */
    return idm__input_read(path, "file", (size_t)1 << 30, &text, NULL) == IDM_OK ? text : NULL;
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

void idm__sweep_iso_now(char *out, size_t size)
{
    time_t t = time(NULL);
    struct tm tm;
    gmtime_r(&t, &tm);
    strftime(out, size, "%Y-%m-%dT%H:%M:%SZ", &tm);
}

/* Claim an item for this worker: true if it was free. */
bool idm__sweep_claim(const exec_ctx *c, const char *item)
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

void idm__sweep_clear_claims(const exec_ctx *c)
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

long idm__sweep_claim_owner(const exec_ctx *c, const char *item)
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

idm_status idm__sweep_take_lock(const exec_ctx *c)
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

void idm__sweep_drop_lock(const exec_ctx *c)
{
    char p[4096];
    snprintf(p, sizeof p, "%s/sweep.lock", c->dir);
    remove(p);
}
