/* gnuplot figures of the program (cli_plot.h). */
#include "cli_plot.h"

#include <errno.h>
#include <fcntl.h>
#include <stdio.h>
#include <string.h>
#include <sys/wait.h>
#include <unistd.h>

bool cli_gnuplot_run(const char *dir, const char *script, char *why, size_t why_size)
{
    char log[4096];
    if (snprintf(log, sizeof log, "%s/%s.log", dir, script) >= (int)sizeof log) {
        snprintf(why, why_size, "path too long");
        return false;
    }
    fflush(NULL); /* the child must not write our buffered output a second time */
    const pid_t pid = fork();
    if (pid < 0) {
        snprintf(why, why_size, "cannot start gnuplot: %s", strerror(errno));
        return false;
    }
    if (pid == 0) {
        const int fd = open(log, O_WRONLY | O_CREAT | O_TRUNC, 0644);
        if (fd >= 0) {
            dup2(fd, STDOUT_FILENO);
            dup2(fd, STDERR_FILENO);
            close(fd);
        }
        if (chdir(dir) == 0)
            execlp("gnuplot", "gnuplot", script, (char *)NULL);
        _exit(127);
    }
    int status;
    while (waitpid(pid, &status, 0) < 0)
        if (errno != EINTR) {
            snprintf(why, why_size, "waiting for gnuplot: %s", strerror(errno));
            return false;
        }
    if (WIFEXITED(status) && WEXITSTATUS(status) == 0) {
        remove(log);
        return true;
    }
    if (WIFEXITED(status) && WEXITSTATUS(status) == 127)
        snprintf(why, why_size, "gnuplot is not on PATH (install gnuplot-nox), or %s cannot be entered", dir);
    else
        snprintf(why, why_size, "gnuplot failed on %s/%s: see %s", dir, script, log);
    return false;
}

bool cli_plot_zt(const char *dir, const char *series, const char *title, double delta, double t_s, char *why,
                 size_t why_size)
{
    char gp[4096], tmp[4200], png[4096], part[4200];
    if (snprintf(gp, sizeof gp, "%s/zt.gp", dir) >= (int)sizeof gp ||
        snprintf(png, sizeof png, "%s/zt.png", dir) >= (int)sizeof png) {
        snprintf(why, why_size, "path too long");
        return false;
    }
    snprintf(tmp, sizeof tmp, "%s.part", gp);
    snprintf(part, sizeof part, "%s.part", png);
    FILE *f = fopen(tmp, "w");
    if (!f) {
        snprintf(why, why_size, "cannot write %s: %s", tmp, strerror(errno));
        return false;
    }
    /* the script names its files relative to the run folder: it can be
     * moved, and rerun there with `gnuplot zt.gp` */
    fprintf(f, "# z(t) of an impactdem run; run in this folder: gnuplot zt.gp\n"
               "set terminal pngcairo size 800,560\nset output 'zt.png.part'\nset datafile separator ','\n"
               "set xlabel 't (ms), from the first contact'\nset ylabel 'z (mm), below the mean surface'\n"
               "set yrange [*:*] reverse\nset grid\nset key top right\nset title \"");
    for (const char *c = title; *c; c++) /* a title is text, never gnuplot syntax */
        if (*c != '"' && *c != '\\' && *c != '\n')
            fputc(*c, f);
    fprintf(f, "\"\n");
    if (delta == delta && t_s == t_s) /* not NaN */
        fprintf(f, "set arrow from %.9g, graph 0 to %.9g, graph 1 nohead dashtype 2 lc rgb 'gray40'\n"
                   "set arrow from graph 0, first %.9g to graph 1, first %.9g nohead dashtype 2 lc rgb 'gray40'\n"
                   "set label 'delta = %.4g mm, t_s = %.4g ms' at graph 0.03, graph 0.06\n",
                1e3 * t_s, 1e3 * t_s, 1e3 * delta, 1e3 * delta, 1e3 * delta, 1e3 * t_s);
    fprintf(f, "plot '%s' every ::1 using ($1*1e3):($2*1e3) with lines lw 2 title 'z(t)'\n", series);
    if (fclose(f) != 0 || rename(tmp, gp) != 0) {
        snprintf(why, why_size, "cannot write %s: %s", gp, strerror(errno));
        remove(tmp);
        return false;
    }
    if (!cli_gnuplot_run(dir, "zt.gp", why, why_size)) {
        remove(part);
        return false;
    }
    if (rename(part, png) != 0) {
        snprintf(why, why_size, "cannot write %s: %s", png, strerror(errno));
        remove(part);
        return false;
    }
    return true;
}
