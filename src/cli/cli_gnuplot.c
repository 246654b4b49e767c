/* gnuplot, the program's (cli.h): the library writes the scripts and the
 * data (idm_analysis_write_figures, fit.gp, side_study.gp, zt.gp) and runs
 * no program; the commands that draw PNGs run gnuplot here. */
#include <stdbool.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "cli.h"
#include "impactdem/analyze.h"

static bool have_gnuplot(void)
{
    const char *path = getenv("PATH");
    if (!path)
        return false;
    char buf[4096];
    const char *p = path;
    while (*p) {
        const char *e = strchr(p, ':');
        size_t n = e ? (size_t)(e - p) : strlen(p);
        if (n > 0 && n + 9 < sizeof buf) {
            memcpy(buf, p, n);
            memcpy(buf + n, "/gnuplot", 9);
            if (access(buf, X_OK) == 0)
                return true;
        }
        if (!e)
            break;
        p = e + 1;
    }
    return false;
}

/* Shell single-quoting of `s` into `out`; false if it does not fit. */
static bool shell_quote(const char *s, char *out, size_t size)
{
    size_t k = 0;
    if (size < 3)
        return false;
    out[k++] = '\'';
    for (; *s; s++) {
        if (*s == '\'') {
            if (k + 5 >= size)
                return false;
            memcpy(out + k, "'\\''", 4);
            k += 4;
        } else {
            if (k + 2 >= size)
                return false;
            out[k++] = *s;
        }
    }
    out[k++] = '\'';
    out[k] = '\0';
    return true;
}

int cli_gnuplot(const char *outdir, const char *const *names, int n, FILE *log)
{
    if (!have_gnuplot()) {
        if (log)
            fprintf(log, "impactdem: gnuplot is not on PATH: no PNG drawn; the .gp scripts and CSV files are in %s "
                         "(run: cd %s && gnuplot %s.gp ...)\n", outdir, outdir, n > 0 ? names[0] : "fig1");
        return -1;
    }
    char q[3000];
    if (!shell_quote(outdir, q, sizeof q)) {
        if (log)
            fprintf(log, "impactdem: warning: output directory name too long for the gnuplot command: %s\n", outdir);
        return -1;
    }
    int drawn = 0;
    for (int k = 0; k < n; k++) {
        char cmd[3200];
        snprintf(cmd, sizeof cmd, "cd %s && gnuplot %s.gp 2>> gnuplot.log", q, names[k]);
        int rc = system(cmd);
        if (rc != 0) {
            if (log)
                fprintf(log, "impactdem: warning: gnuplot failed on %s.gp (status %d; see %s/gnuplot.log)\n", names[k],
                        rc, outdir);
        } else {
            drawn++;
        }
    }
    return drawn;
}

idm_status cli_analysis_figures(const idm_run_set *set, const idm_analysis *a, const char *outdir, FILE *log)
{
    idm_status st = idm_analysis_write_figures(set, a, outdir, log);
    if (st != IDM_OK)
        return st;
    const char *const *figs;
    const int nf = idm_analysis_figure_names(a, &figs);
    const int drawn = cli_gnuplot(outdir, figs, nf, log);
    if (log && drawn >= 0)
        fprintf(log, "impactdem analyze: gnuplot drew %d of %d figures (fig1.png ... fig7.png, fig2b.png, fig7b.png) in %s\n",
                drawn, nf, outdir);
    return IDM_OK;
}
