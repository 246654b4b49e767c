/* `impact --bed auto` (cli_bed_auto.h). */
#include "cli_bed_auto.h"

#include <errno.h>
#include <inttypes.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

#include "cli.h"
#include "impactdem/bed.h"
#include "impactdem/prepare.h"
#include "impactdem/status.h"
#include "util/progress.h"

bool cli_bed_cache_folder(const char *option, char *out, size_t size)
{
    const char *env = getenv("IMPACTDEM_BED_CACHE"), *xdg = getenv("XDG_CACHE_HOME"), *home = getenv("HOME");
    int n;
    if (option && *option)
        n = snprintf(out, size, "%s", option);
    else if (env && *env)
        n = snprintf(out, size, "%s", env);
    else if (xdg && *xdg == '/')
        n = snprintf(out, size, "%s/impactdem/beds", xdg);
    else if (home && *home == '/')
        n = snprintf(out, size, "%s/.cache/impactdem/beds", home);
    else
        return false;
    return n > 0 && (size_t)n < size;
}

/* mkdir -p; false with errno set if a part cannot be made or is not a folder */
static bool make_folders(const char *dir)
{
    char p[4096];
    if (snprintf(p, sizeof p, "%s", dir) >= (int)sizeof p) {
        errno = ENAMETOOLONG;
        return false;
    }
    for (char *c = p + 1;; c++) {
        if (*c == '/' || *c == '\0') {
            const char keep = *c;
            *c = '\0';
            if (mkdir(p, 0777) != 0 && errno != EEXIST)
                return false;
            *c = keep;
            if (!keep)
                break;
        }
    }
    struct stat s;
    if (stat(dir, &s) != 0)
        return false;
    if (!S_ISDIR(s.st_mode)) {
        errno = ENOTDIR;
        return false;
    }
    return true;
}

/* The parameters a bed is made of, as the sweep gives them to a bed of its
 * plan (the same bed, bit for bit, as a sweep's bed of that size and seed). */
static void bed_params(const idm_params *p, const idm_run_estimate *est, int threads, idm_params *out)
{
    *out = *p;
    out->bed.width = est->width;
    out->bed.height = est->height;
    out->bed.grains = est->grains;
    if (threads > 0)
        out->integration.threads = threads;
}

/* FNV-1a 64 of every parameter that describes a bed (idm_params_describe_bed) */
static uint64_t bed_checksum(const idm_params *p)
{
    uint64_t h = 0xcbf29ce484222325ULL;
    const char *section, *key;
    char value[64];
    for (int i = 0; idm_params_entry(p, i, &section, &key, value, sizeof value); i++) {
        if (!idm_params_describe_bed(section, key))
            continue;
        for (const char *s[] = {section, ".", key, "=", value, ";"}, **q = s; q < s + 6; q++)
            for (const unsigned char *c = (const unsigned char *)*q; *c; c++)
                h = (h ^ *c) * 0x100000001b3ULL;
    }
    return h;
}

static volatile sig_atomic_t stop_signal = 0;
static void on_signal(int sig)
{
    (void)sig;
    stop_signal = 1;
}
/* the progress line `prepare` prints, and the signal that stops at a checkpoint */
static bool go_on(void *user, const idm_prepare_progress *pr)
{
    idm_progress *prog = user;
    char text[200];
    snprintf(text, sizeof text, "bed %-8s t=%.4fs KE/grain=%.2e J vmax=%.2e m/s", pr->stage, pr->sim_time,
             pr->kinetic_per_grain, pr->max_speed);
    idm_progress_update(prog, pr->stage[0] == 's' ? 0.3 : (pr->stage[0] == 'h' ? 0.6 : 0.95), text, false);
    return !stop_signal;
}

int cli_bed_auto(const char *cmd, const idm_params *p, const char *cache, int threads, bool quiet,
                 idm_run_estimate *est, char *path, size_t size)
{
    idm_sweep_rules rules;
    idm_sweep_rules_default(&rules);
    idm_status st = idm_sweep_estimate_run(p, &rules, p->impact.diameter, p->impact.density_ratio,
                                           p->impact.impact_speed, threads > 0 ? threads : 1, est);
    if (st != IDM_OK)
        return cli_report(cmd, st);
    idm_params pb;
    bed_params(p, est, threads, &pb);
    const uint64_t sum = bed_checksum(&pb);
    if (snprintf(path, size, "%s/bed-w%.6g_h%.6g_s%" PRIu64 "-%08" PRIx64 ".h5", cache, 1e3 * est->width,
                 1e3 * est->height, pb.bed.seed, sum >> 32) >= (int)size) {
        cli_error(cmd, "--bed-cache '%s': path too long", cache);
        return 2;
    }
    struct stat s;
    if (stat(path, &s) == 0) {
        idm_bed bed;
        if ((st = idm_bed_load(&bed, path)) != IDM_OK)
            return cli_error(cmd, "the cached bed %s cannot be read (%s): remove it to prepare it again", path,
                             idm_last_error());
        char diff[900];
        const int nd = idm_bed_params_differences(&bed, &pb, diff, sizeof diff);
        const bool fits = nd == 0 && bed.n == est->grains && bed.width == est->width;
        idm_bed_free(&bed);
        if (!fits)
            return cli_error(cmd, "the cached bed %s is not the bed this run needs (%s): remove it to prepare it "
                             "again", path, nd ? diff : "another size");
        if (!quiet)
            fprintf(stderr, "impactdem %s: bed auto: %s (%.4g x %.4g mm, %d grains), from the cache\n", cmd, path,
                    1e3 * est->width, 1e3 * est->height, est->grains);
        return 0;
    }
    if (!make_folders(cache))
        return cli_error(cmd, "--bed-cache '%s': cannot create the folder: %s", cache, strerror(errno));
    char checkpoint[4200];
    snprintf(checkpoint, sizeof checkpoint, "%s.prep", path);
    if (!quiet)
        fprintf(stderr,
                "impactdem %s: bed auto: preparing %d grains in %.4g x %.4g mm (expected depth %.3g mm + %.3g d "
                "below it) into %s, about %.0f s at %d thread%s%s\n",
                cmd, est->grains, 1e3 * est->width, 1e3 * est->height, 1e3 * est->delta_estimate,
                rules.margin_factor, path, est->bed_seconds, threads > 0 ? threads : 1, threads > 1 ? "s" : "",
                stat(checkpoint, &s) == 0 ? ", going on from its checkpoint" : "");
    struct sigaction sa, old_int, old_term;
    memset(&sa, 0, sizeof sa);
    sa.sa_handler = on_signal;
    sigemptyset(&sa.sa_mask);
    sigaction(SIGINT, &sa, &old_int);
    sigaction(SIGTERM, &sa, &old_term);
    idm_bed bed;
    idm_progress prog;
    idm_progress_init(&prog, quiet);
    st = idm_bed_prepare_resumable(&pb, est->width, est->grains, checkpoint, &bed, go_on, &prog);
    idm_progress_done(&prog);
    sigaction(SIGINT, &old_int, NULL);
    sigaction(SIGTERM, &old_term, NULL);
    if (st == IDM_ERR_INTERRUPTED) {
        fprintf(stderr, "impactdem %s: bed auto: stopped by a signal; the same command goes on from %s\n", cmd,
                checkpoint);
        return 1;
    }
    if (st != IDM_OK)
        return cli_report(cmd, st);
    st = idm_bed_save(&bed, path);
    idm_bed_free(&bed);
    if (st != IDM_OK)
        return cli_report(cmd, st);
    remove(checkpoint); /* only once the bed is on disk */
    return 0;
}
