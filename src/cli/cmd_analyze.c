/* `impactdem analyze DIR`: scaling laws, force decomposition and stopping time
 * of a sweep of runs (figs. 1-7 of the paper; definitions in docs/analysis.md). */
#include <getopt.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "cli.h"
#include "cli_output.h"
#include "impactdem/analyze.h"
#include "impactdem/paper_protocol.h"

static const char *HELP =
    "usage: impactdem analyze DIR [--json] [--figures] [--out OUTDIR] [--depths z1,z2,...] [--window W]\n"
    "                         [--d-range LO:HI] [--paper-protocol [--extra DIR2]] [--quiet]\n"
    "Reads every run folder under DIR (a folder with summary.json and series.csv; folders\n"
    "with failed.json are counted as failed) and fits:\n"
    "  alpha, beta, A of delta/d = A (rho/rho_g)^beta (H/d)^alpha (figs. 2, 3, eq. 2.1),\n"
    "  F_z/m and d_1 from -dv/dt + g = F_z/m + v^2/d_1 at fixed depths (figs. 4-6), a_z, a_v of eq. (4.2),\n"
    "  the stopping-time plateau t_s/tau_z for v_i/V > 2 (fig. 7),\n"
    "and compares eq. (4.2) solved with the fitted and the paper's a_z, a_v to every run.\n"
    "  --json               the full analysis as JSON on stdout\n"
    "  --figures            write fig1..fig7 .csv and .gp, analysis.json, and draw fig*.png with\n"
    "                       gnuplot if it is on PATH, into OUTDIR\n"
    "  --out OUTDIR         where --figures writes (default DIR/analysis)\n"
    "  --depths z1,z2,...   depths of the force decomposition, m (default 1.0, 1.5, 2.0 times d)\n"
    "  --window W           half-width of the depth window of figs. 4-6, as a fraction of d\n"
    "                       (default 0.1); with another, the runs' force_points.json are left as\n"
    "                       they are and runs without series.csv give no force points\n"
    "  --d-range LO:HI      fit only the runs with LO <= d/d_g <= HI (the paper's range: 20:100);\n"
    "                       the others are named on stderr and left out of every fit and figure\n"
    "  --paper-protocol     also figs. 4-7 the way the paper measured them (fixed depths of\n"
    "                       20-50 mm, its selections, bootstrap errors over runs): JSON\n"
    "                       'paper_protocol', figures fig4_paper, fig5_paper, fig6_paper\n"
    "  --extra DIR2         with --paper-protocol: runs that only add force points at fixed\n"
    "                       depths where no run of DIR of the same impact has one (e.g. the same\n"
    "                       impacts again with their series kept); may be given several times\n"
    "  --quiet              no notes on stderr\n"
    "  --help               this text\n";

static bool parse_depths(const char *arg, idm_analysis_options *o)
{
    char buf[1024];
    if (strlen(arg) >= sizeof buf) {
        cli_error("analyze", "--depths list too long");
        return false;
    }
    strcpy(buf, arg);
    o->n_depths = 0;
    char *save = NULL;
    for (char *tok = strtok_r(buf, ",", &save); tok; tok = strtok_r(NULL, ",", &save)) {
        double z;
        if (!cli_parse_double("--depths", tok, &z))
            return false;
        if (!(z > 0)) {
            cli_error("analyze", "--depths %s: each depth must be > 0 (m)", tok);
            return false;
        }
        if (o->n_depths >= IDM_ANALYSIS_MAX_DEPTHS) {
            cli_error("analyze", "--depths: at most %d depths", IDM_ANALYSIS_MAX_DEPTHS);
            return false;
        }
        o->depths[o->n_depths++] = z;
    }
    if (o->n_depths == 0) {
        cli_error("analyze", "--depths '%s': no depth given", arg);
        return false;
    }
    o->depths_in_metres = true;
    return true;
}

/* --d-range LO:HI, in grain diameters */
static bool parse_range(const char *arg, double *lo, double *hi)
{
    const char *colon = strchr(arg, ':');
    char buf[64];
    if (!colon || (size_t)(colon - arg) >= sizeof buf) {
        cli_error("analyze", "--d-range '%s': expected LO:HI in grain diameters, e.g. 20:100", arg);
        return false;
    }
    memcpy(buf, arg, (size_t)(colon - arg));
    buf[colon - arg] = '\0';
    if (!cli_parse_double("--d-range", buf, lo) || !cli_parse_double("--d-range", colon + 1, hi))
        return false;
    if (!(*lo >= 0 && *hi >= *lo)) {
        cli_error("analyze", "--d-range '%s': needs 0 <= LO <= HI", arg);
        return false;
    }
    return true;
}

int cmd_analyze(int argc, char **argv)
{
    enum { O_JSON = 1, O_FIGURES, O_OUT, O_DEPTHS, O_WINDOW, O_RANGE, O_PROTOCOL, O_EXTRA, O_QUIET, O_HELP };
    static const struct option opts[] = {{"json", no_argument, 0, O_JSON},
                                         {"figures", no_argument, 0, O_FIGURES},
                                         {"out", required_argument, 0, O_OUT},
                                         {"depths", required_argument, 0, O_DEPTHS},
                                         {"window", required_argument, 0, O_WINDOW},
                                         {"d-range", required_argument, 0, O_RANGE},
                                         {"paper-protocol", no_argument, 0, O_PROTOCOL},
                                         {"extra", required_argument, 0, O_EXTRA},
                                         {"quiet", no_argument, 0, O_QUIET},
                                         {"help", no_argument, 0, O_HELP},
                                         {0, 0, 0, 0}};
    idm_analysis_options o;
    idm_analysis_options_default(&o);
    bool json = false, figures = false, quiet = false, protocol = false;
    enum { MAX_EXTRA = 8 };
    const char *extra_dirs[MAX_EXTRA];
    int n_extra = 0;
    double d_lo = 0, d_hi = INFINITY;
    const char *outdir = NULL;
    int opt;
    while ((opt = getopt_long(argc, argv, "", opts, NULL)) != -1) {
        switch (opt) {
        case O_JSON: json = true; break;
        case O_FIGURES: figures = true; break;
        case O_OUT: outdir = optarg; break;
        case O_DEPTHS: if (!parse_depths(optarg, &o)) return 2; break;
        case O_WINDOW:
            if (!cli_parse_double("--window", optarg, &o.window))
                return 2;
            if (!(o.window > 0 && o.window <= 1)) {
                cli_error("analyze", "--window %s: the half-width must be in (0, 1] (fraction of d)", optarg);
                return 2;
            }
            break;
        case O_RANGE: if (!parse_range(optarg, &d_lo, &d_hi)) return 2; break;
        case O_PROTOCOL: protocol = true; break;
        case O_EXTRA:
            if (n_extra == MAX_EXTRA) {
                cli_error("analyze", "--extra: at most %d folders", MAX_EXTRA);
                return 2;
            }
            extra_dirs[n_extra++] = optarg;
            break;
        case O_QUIET: quiet = true; break;
        case O_HELP: fputs(HELP, stdout); return 0;
        default: return cli_usage_error("analyze", argv, HELP);
        }
    }
    if (optind >= argc) {
        cli_error("analyze", "the run directory DIR is required");
        fputs(HELP, stderr);
        return 2;
    }
    if (optind + 1 < argc) {
        cli_error("analyze", "unexpected argument '%s'", argv[optind + 1]);
        return 2;
    }
    if (n_extra > 0 && !protocol) {
        cli_error("analyze", "--extra is only used with --paper-protocol");
        return 2;
    }
    if (outdir && !figures) {
        cli_error("analyze", "--out is only used with --figures");
        return 2;
    }
    const char *dir = argv[optind];
    char def_out[4096];
    if (figures && !outdir) {
        snprintf(def_out, sizeof def_out, "%s/analysis", dir);
        outdir = def_out;
    }
    /* the outputs before any work: the analysis writes force_points.json into the runs */
    if (figures && !cli_output_ok("analyze", "--out", outdir, true, NULL))
        return 2;
    idm_run_set set;
    idm_status st = idm_runs_load(dir, &set);
    if (st != IDM_OK)
        return cli_report_input("analyze", st);
    if (set.n == 0 && set.n_failed == 0 && set.n_skipped == 0) {
        cli_error("analyze", "no run folder (summary.json or failed.json) under '%s'", dir);
        idm_runs_free(&set);
        return 2;
    }
    if (set.n == 0) {
        if (set.n_skipped > 0)
            cli_error("analyze", "no run to analyse under '%s': %d summar%s refused (first: %s: %s), %d failed", dir,
                      set.n_skipped, set.n_skipped > 1 ? "ies" : "y", set.skipped[0].dir, set.skipped[0].reason,
                      set.n_failed);
        else
            cli_error("analyze", "no run to analyse under '%s': all %d runs failed", dir, set.n_failed);
        idm_runs_free(&set);
        return 2;
    }
    /* the extra runs too before any work (the analysis writes force_points.json into the runs) */
    idm_run_set extra = {0};
    for (int k = 0; k < n_extra; k++) {
        idm_run_set more;
        if ((st = idm_runs_load(extra_dirs[k], &more)) != IDM_OK ||
            (st = idm_runs_append(&extra, &more)) != IDM_OK) {
            idm_runs_free(&extra);
            idm_runs_free(&set);
            return cli_report_input("analyze", st);
        }
    }
    idm_run_set outside;
    if ((st = idm_runs_split_by_size(&set, d_lo, d_hi, &outside)) != IDM_OK) {
        idm_runs_free(&extra);
        idm_runs_free(&set);
        return cli_report("analyze", st);
    }
    if (!quiet)
        for (int i = 0; i < outside.n; i++)
            fprintf(stderr, "impactdem analyze: note: %s: d = %g d_g is outside --d-range %g:%g, left out\n",
                    outside.runs[i].name, outside.runs[i].d / outside.runs[i].grain_diameter, d_lo, d_hi);
    idm_runs_free(&outside);
    o.d_over_dg_min = d_lo;
    o.d_over_dg_max = d_hi;
    idm_analysis a;
    st = idm_analysis_run(&set, &o, &a);
    if (st != IDM_OK) {
        idm_runs_free(&extra);
        idm_runs_free(&set);
        return cli_report("analyze", st);
    }
    idm_paper_protocol pp;
    bool have_pp = false;
    if (protocol) {
        idm_protocol_options po;
        idm_protocol_options_default(&po);
        po.window = o.window;
        po.min_runs = o.min_runs_per_depth;
        po.plateau_onset = o.plateau_onset;
        if ((st = idm_paper_protocol_run(&set, &extra, &po, &pp)) == IDM_OK) {
            have_pp = true;
            a.protocol = &pp;
        }
        if (st != IDM_OK) {
            idm_runs_free(&extra);
            idm_analysis_free(&a);
            idm_runs_free(&set);
            return cli_report("analyze", st);
        }
        idm_runs_free(&extra);
    }
    int rc = 0;
    if (json) {
        char *s = idm_analysis_json(&set, &a);
        if (!s) {
            cli_error("analyze", "no memory for the JSON report");
            rc = 1;
        } else {
            cli_print_json_text(s);
            free(s);
        }
    } else {
        idm_analysis_print(&set, &a, stdout);
    }
    if (rc == 0 && figures) {
        st = cli_analysis_figures(&set, &a, outdir, quiet ? NULL : stderr);
        if (st != IDM_OK)
            rc = cli_report("analyze", st);
    }
    idm_analysis_free(&a); /* before the protocol it points to */
    if (have_pp)
        idm_paper_protocol_free(&pp);
    idm_runs_free(&set);
    return rc;
}
