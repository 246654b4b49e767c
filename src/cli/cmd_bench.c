/* `impactdem bench`: cost per particle-step of the engine on a settled bed,
 * at rest or with a projectile ploughing in, with the phase split. Beds are
 * prepared once and cached (see --bed / --cache). Benchmarks measure speed;
 * no test ever asserts a time. */
#include <cJSON.h>
#include <getopt.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <unistd.h>

#include "cli.h"
#include "cli_output.h"
#include "core/world_hooks.h"
#include "io/io_internal.h"
#include "impactdem/bed.h"
#include "impactdem/impact.h"
#include "impactdem/prepare.h"
#include "util/clock.h"
#include "util/median.h"

static const char *HELP =
    "usage: impactdem bench [--grains N] [--steps S] [--threads T] [--impact] [--friction MU] [--bed FILE] [--repeat K] [--json]\n"
    "Runs S steps on a settled bed of N grains (prepared once and cached) and reports\n"
    "ns per particle-step (wall / (grains x steps)), the phase split, rebuilds,\n"
    "neighbours and contacts per grain and memory per grain. --impact adds a\n"
    "projectile of 30 d_g (rho = rho_g) entering the bed at 2 m/s. It also names the\n"
    "square roots the pass took: IDM_ROOTS=auto|hardware|fma in the environment\n"
    "(auto, the default, times both in the first steps; the results are the same bits),\n"
    "and on several threads the share of the work each holds (the partition follows\n"
    "their measured speeds). Ends with a PERF line for grepping (on stderr with --json,\n"
    "so that stdout is the JSON document alone).\n"
    "  --grains N     bed size (default 30000; bed width = 2 x height)\n"
    "  --steps S      steps per repetition (default 2000)\n"
    "  --repeat K     repetitions; the median is reported (default 3)\n"
    "  --bed FILE     use this bed instead of a cached one\n"
    "  --friction MU  the pass with friction.mu = MU on the same bed (default: the configuration's)\n"
    "  --tile K       run on K copies of the bed side by side (K x the grains, same depth):\n"
    "                 large settled beds without preparing them (default 1)\n"
    "  --cache DIR    where prepared beds are kept (default $TMPDIR or /tmp)\n" CLI_COMMON_HELP;

/* K copies of a settled bed side by side, the inner walls removed. A grain
 * that touched a wall now meets the copy's grain that touched the other
 * wall: the seams hold no overlap, and the copies stay at rest. */
static idm_status tile_bed(idm_bed *bed, int k)
{
    idm_bed t;
    idm_status st = idm_bed_alloc(&t, bed->n * k);
    if (st != IDM_OK)
        return st;
    t.box_height = bed->box_height;
    t.params = bed->params;
    t.props = bed->props;
    t.prov = bed->prov;
    for (int c = 0; c < k; c++)
        for (int i = 0; i < bed->n; i++) {
            int q = c * bed->n + i;
            t.x[q] = bed->x[i] + c * bed->width;
            t.y[q] = bed->y[i];
            t.vx[q] = bed->vx[i];
            t.vy[q] = bed->vy[i];
            t.r[q] = bed->r[i];
            t.m[q] = bed->m[i];
            t.id[q] = (uint32_t)q;
        }
    t.width = bed->width * k;
    idm_bed_free(bed);
    *bed = t;
    return IDM_OK;
}

int cmd_bench(int argc, char **argv)
{
    static const struct option opts[] = {{"grains", required_argument, 0, 'n'}, {"steps", required_argument, 0, 's'},
                                         {"impact", no_argument, 0, 'i'},      {"bed", required_argument, 0, 'b'},
                                         {"repeat", required_argument, 0, 'k'}, {"cache", required_argument, 0, 'c'},
                                         {"tile", required_argument, 0, 't'},  {"friction", required_argument, 0, 'f'},
                                         CLI_COMMON_OPTIONS,                   {0, 0, 0, 0}};
    cli_common c = {.threads = -1};
    long grains = 30000, steps = 2000, repeat = 3, tile = 1;
    bool impact = false;
    double mu_bench = -1; /* --friction: the pass with friction.mu (and mu_wall, mu_projectile) = MU */
    const char *bed_path = NULL, *cache = getenv("TMPDIR");
    int opt;
    while ((opt = getopt_long(argc, argv, "", opts, NULL)) != -1) {
        int h = cli_common_option(&c, opt, optarg);
        if (h == 2) { fputs(HELP, stdout); return 0; }
        if (h < 0) return 2;
        if (h == 1) continue;
        switch (opt) {
        case 'n': if (!cli_parse_int("--grains", optarg, &grains)) return 2; break;
        case 's': if (!cli_parse_int("--steps", optarg, &steps)) return 2; break;
        case 'k': if (!cli_parse_int("--repeat", optarg, &repeat)) return 2; break;
        case 't': if (!cli_parse_int("--tile", optarg, &tile)) return 2; break;
        case 'i': impact = true; break;
        case 'f':
            if (!cli_parse_double("--friction", optarg, &mu_bench) || !(mu_bench >= 0 && mu_bench <= 10)) {
                cli_error("bench", "--friction must be a coefficient in [0, 10] (got '%s')", optarg);
                return 2;
            }
            break;
        case 'b': bed_path = optarg; break;
        case 'c': cache = optarg; break;
        default: return cli_usage_error("bench", argv, HELP);
        }
    }
    if (grains < 10 || steps < 1 || repeat < 1 || repeat > 100 || tile < 1 || tile > 1000) {
        cli_error("bench", "need --grains >= 10, --steps >= 1, 1 <= --repeat <= 100, "
                        "1 <= --tile <= 1000");
        return 2;
    }
    idm_params p;
    int rc = cli_load_params(&c, &p);
    if (rc)
        return rc;
    idm_bed bed;
    idm_status st;
    char cached[4096];
    if (!bed_path) {
        /* the bed format in the name: a cache of an older format is not picked up */
        snprintf(cached, sizeof cached, "%s/impactdem-bench-%ld-seed%llu-bed%d.h5", cache ? cache : "/tmp", grains,
                 (unsigned long long)p.bed.seed, IDM_BED_FORMAT_VERSION);
        bed_path = cached;
        struct stat sb;
        if (stat(cached, &sb) != 0) {
            /* the cache folder is made if missing, and checked before
             * minutes of preparation could be lost to it */
            if (cache && stat(cache, &sb) != 0)
                (void)idm__make_dir(cache, false); /* a folder that cannot be made is refused just below */
            if (!cli_output_ok("bench", "--cache", cached, false, NULL))
                return 2;
            /* width = 2 x height at phi 0.83: W^2/2 * 0.83 = N * area */
            double area = M_PI / 4 * 1.0133 * p.material.grain_diameter * p.material.grain_diameter;
            double width = sqrt(2.0 * grains * area / 0.83);
            if (!c.quiet)
                fprintf(stderr, "bench: preparing a %ld-grain bed (%.3g m wide) once, cached as %s\n", grains, width,
                        cached);
            st = idm_bed_prepare(&p, width, (int)grains, &bed, NULL, NULL);
            if (st == IDM_OK)
                st = idm_bed_save(&bed, cached);
            if (st != IDM_OK)
                return cli_report("bench", st);
            idm_bed_free(&bed);
        }
    }
    st = idm_bed_load(&bed, bed_path);
    if (st != IDM_OK)
        return cli_report("bench", st);
    if (tile > 1 && (st = tile_bed(&bed, (int)tile)) != IDM_OK) {
        idm_bed_free(&bed);
        return cli_report("bench", st);
    }
    if (mu_bench >= 0) { /* the bed as prepared (frictionless: the cache's), impacted with friction */
        p.friction.mu = mu_bench;
        p.friction.mu_wall = p.friction.mu_projectile = NAN;
    }
    double *ns = malloc((size_t)repeat * sizeof *ns);
    idm_world *w = NULL;
    idm_timers tm = {0};
    uint64_t rebuilds = 0, in_place = 0;
    double wall_total = 0;
    for (long k = 0; k < repeat; k++) {
        st = idm_bed_to_world(&bed, &p, &w);
        if (st != IDM_OK)
            break;
        if (impact) {
            double d = 30 * p.material.grain_diameter, x0 = 0.5 * bed.width;
            double y = idm_impact_touch_height(&bed, x0, 0.5 * d);
            idm_world_set_projectile(w, x0, y - 1e-6, 0, -2.0, d, p.material.grain_density);
        }
        st = idm_world_advance(w, 1); /* first build and forces, outside the timing */
        if (st != IDM_OK)
            break;
        const idm_world_stats s0 = idm_world_get_stats(w);
        double t0 = idm_clock_seconds();
        st = idm_world_advance(w, (uint64_t)steps);
        idm_world_sync(w);
        double wall = idm_clock_seconds() - t0;
        if (st != IDM_OK)
            break;
        const idm_world_stats s1 = idm_world_get_stats(w);
        ns[k] = 1e9 * wall / ((double)steps * idm_world_get_state(w).n);
        wall_total += wall;
        tm.force += s1.timers.force - s0.timers.force;
        tm.neighbour += s1.timers.neighbour - s0.timers.neighbour;
        tm.integrate += s1.timers.integrate - s0.timers.integrate;
        rebuilds += s1.rebuilds - s0.rebuilds;
        in_place += s1.rebuilds_in_place - s0.rebuilds_in_place;
        if (k + 1 < repeat) {
            idm_world_destroy(w);
            w = NULL;
        }
    }
    if (st != IDM_OK) {
        idm_world_destroy(w);
        idm_bed_free(&bed);
        free(ns);
        return cli_report("bench", st);
    }
    qsort(ns, (size_t)repeat, sizeof *ns, idm__cmp_double);
    double median = ns[repeat / 2], lo = ns[0], hi = ns[repeat - 1];
    long contacts;
    double mean_ov, max_ov;
    idm_world_contact_stats(w, &contacts, &mean_ov, &max_ov);
    const idm_world_stats stats = idm_world_get_stats(w);
    const int n = idm_world_get_state(w).n;
    double neighbours = 2.0 * (double)stats.neighbour_pairs / n;
    double contacts_per = 2.0 * (double)contacts / n;
    double bytes_per = (double)stats.memory_bytes / n;
    struct rusage ru;
    getrusage(RUSAGE_SELF, &ru);
    double other = wall_total - tm.force - tm.neighbour - tm.integrate;
    const char *mode = impact ? "impact" : "rest";
    int threads = stats.threads;
    double shares[64];
    int nshares = idm__world_thread_shares(w, shares, 64);
    nshares = nshares < 64 ? nshares : 64;
    /* how OpenMP's idle threads wait (main.c): the program's default, or the environment's */
    char wait[128];
    const char *set_by_us = getenv("IMPACTDEM_OMP_WAIT"), *policy = getenv("OMP_WAIT_POLICY"),
               *spin = getenv("GOMP_SPINCOUNT");
    if (set_by_us)
        snprintf(wait, sizeof wait, "%s", set_by_us);
    else if (policy || spin)
        snprintf(wait, sizeof wait, "%s%s%s%s%s (set in the environment)", policy ? "OMP_WAIT_POLICY=" : "",
                 policy ? policy : "", policy && spin ? " " : "", spin ? "GOMP_SPINCOUNT=" : "", spin ? spin : "");
    else
        snprintf(wait, sizeof wait, "the OpenMP runtime's default");
    if (c.json) {
        cJSON *j = cJSON_CreateObject();
        cJSON_AddNumberToObject(j, "ns_per_particle_step", median);
        cJSON_AddNumberToObject(j, "ns_min", lo);
        cJSON_AddNumberToObject(j, "ns_max", hi);
        cJSON_AddNumberToObject(j, "grains", n);
        cJSON_AddNumberToObject(j, "steps", (double)steps);
        cJSON_AddNumberToObject(j, "repeat", (double)repeat);
        cJSON_AddNumberToObject(j, "threads", threads);
        cJSON_AddStringToObject(j, "mode", mode);
        cJSON_AddStringToObject(j, "roots", stats.root_kernel);
        cJSON_AddStringToObject(j, "omp_wait", wait);
        cJSON_AddItemToObject(j, "thread_shares", cJSON_CreateDoubleArray(shares, nshares));
        cJSON_AddNumberToObject(j, "force_fraction", tm.force / wall_total);
        cJSON_AddNumberToObject(j, "neighbour_fraction", tm.neighbour / wall_total);
        cJSON_AddNumberToObject(j, "integrate_fraction", tm.integrate / wall_total);
        cJSON_AddNumberToObject(j, "other_fraction", other / wall_total);
        cJSON_AddNumberToObject(j, "rebuilds_per_1000_steps", 1000.0 * (double)rebuilds / ((double)steps * repeat));
        cJSON_AddNumberToObject(j, "rebuilds_in_place_fraction", rebuilds ? (double)in_place / (double)rebuilds : 0.0);
        cJSON_AddNumberToObject(j, "neighbours_per_grain", neighbours);
        cJSON_AddNumberToObject(j, "contacts_per_grain", contacts_per);
        cJSON_AddNumberToObject(j, "bytes_per_grain", bytes_per);
        cJSON_AddNumberToObject(j, "friction_mu", p.friction.mu);
        cJSON_AddNumberToObject(j, "peak_rss_bytes_per_grain", (double)ru.ru_maxrss * 1024.0 / n);
        cli_print_json(j);
    } else {
        printf("bench %s: %d grains, %ld steps x %ld, %d threads\n", mode, n, steps, repeat, threads);
        printf("  ns per particle-step: median %.3f (min %.3f, max %.3f)\n", median, lo, hi);
        printf("  split: force %.1f %%, neighbour %.1f %%, integrate %.1f %%, other %.1f %%\n",
               100 * tm.force / wall_total, 100 * tm.neighbour / wall_total, 100 * tm.integrate / wall_total,
               100 * other / wall_total);
        printf("  rebuilds per 1000 steps %.2f (%.0f %% in place), neighbours/grain %.2f, contacts/grain %.2f\n",
               1000.0 * (double)rebuilds / ((double)steps * repeat),
               rebuilds ? 100.0 * (double)in_place / (double)rebuilds : 0.0, neighbours, contacts_per);
        printf("  memory %.0f bytes/grain (world), peak RSS %.0f bytes/grain\n", bytes_per,
               (double)ru.ru_maxrss * 1024.0 / n);
        const char *choice = getenv("IDM_ROOTS"); /* applied by cli_load_params */
        printf("  roots: %s (%s)\n", stats.root_kernel,
               choice && *choice && strcmp(choice, "auto") != 0 ? "set by IDM_ROOTS"
                                                               : "auto: the faster in the first steps; "
                                                                 "IDM_ROOTS=hardware|fma to choose");
        printf("  OpenMP idle threads: %s\n", wait);
        if (nshares > 1) {
            printf("  partition: the threads hold");
            for (int t = 0; t < nshares; t++)
                printf(" %.3f", shares[t]);
            printf(" of the work (by their measured speeds)\n");
        }
    }
    /* with --json, stdout stays one JSON document: the PERF line goes to stderr */
    fprintf(c.json ? stderr : stdout,
            "PERF mode=%s grains=%d steps=%ld threads=%d ns_per_particle_step=%.3f min=%.3f max=%.3f roots=%s "
            "friction=%g model=%s bytes_per_grain=%.0f\n", mode, n, steps, threads, median, lo, hi,
            stats.root_kernel, p.friction.mu, idm_params_friction_on(&p) ? idm_friction_model_name(p.friction.model) : "none",
            bytes_per);
    idm_world_destroy(w);
    idm_bed_free(&bed);
    free(ns);
    return 0;
}
