/* Internal: progress reporting for long runs: a redrawn bar on a terminal,
 * plain log lines every `log_seconds` otherwise, nothing when quiet. */
#ifndef IMPACTDEM_SRC_PROGRESS_H
#define IMPACTDEM_SRC_PROGRESS_H

#include <stdbool.h>
#include <stdio.h>
#include <unistd.h>

#include "util/clock.h"

typedef struct idm_progress {
    bool quiet, tty;
    double t_start, t_last;
    double log_seconds;
    FILE *out;
} idm_progress;

static inline void idm_progress_init(idm_progress *p, bool quiet)
{
    p->quiet = quiet;
    p->out = stderr;
    p->tty = isatty(fileno(stderr)) != 0;
    p->t_start = p->t_last = idm_clock_seconds();
    p->log_seconds = 10.0;
}

/* fraction in [0,1] (estimated), text: what to show after the bar. */
static inline void idm_progress_update(idm_progress *p, double fraction, const char *text, bool force)
{
    if (p->quiet)
        return;
    double now = idm_clock_seconds();
    double interval = p->tty ? 0.25 : p->log_seconds;
    if (!force && now - p->t_last < interval)
        return;
    p->t_last = now;
    double elapsed = now - p->t_start;
    double eta = fraction > 1e-6 ? elapsed * (1.0 - fraction) / fraction : 0.0;
    if (fraction > 1) fraction = 1;
    if (fraction < 0) fraction = 0;
    if (p->tty) {
        char bar[21];
        int k = (int)(fraction * 20);
        for (int i = 0; i < 20; i++)
            bar[i] = i < k ? '#' : '.';
        bar[20] = '\0';
        fprintf(p->out, "\r[%s] %s ETA %.0fs  \033[K", bar, text, eta);
    } else {
        fprintf(p->out, "[%6.0fs] %s (%.0f%%, ETA %.0fs)\n", elapsed, text, 100 * fraction, eta);
    }
    fflush(p->out);
}

static inline void idm_progress_done(idm_progress *p)
{
    if (!p->quiet && p->tty)
        fputc('\n', p->out);
}

#endif
