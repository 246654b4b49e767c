/* REPORT.md of the friction campaign (friction_report.h, docs/friction/plan.md).
 *
 * The cases are the series of the `mu` plan (each one impact, d, rho/rho_g
 * and v_i, at every coefficient on two beds or more), the coefficients its
 * runs' mu; nothing here knows the campaign's numbers, so the plans alone
 * say what is run and reported. A point is the runs of one case, one mu and
 * one kind of bed: DIR/mu holds the frictional beds' (and mu = 0, on the
 * frictionless packing), DIR/mu_flat the same impacts on frictionless
 * beds. delta(mu) is fitted per case and kind of bed by least squares
 * (idm_fit_ols), with a bed jackknife over the beds' seeds; parts 2-4 are
 * the paper analysis of DIR/exponents at both coefficients (the caller's).
 * Definitions: docs/friction/plan.md. */
#include "impactdem/friction_report.h"

#include <math.h>
#include <stddef.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "analysis/analysis_internal.h"
#include "analysis/force_points.h"
#include "analysis/report_parts.h"
#include "core/fail.h"
#include "impactdem/bed.h"
#include "impactdem/fit.h"
#include "impactdem/model.h"
#include "impactdem/trajectory_fit.h"
#include "impactdem/version.h"
#include "io/io_internal.h"

const char *const idm_friction_part_names[IDM_FRICTION_PARTS] = {"mu", "mu_flat", "exponents"};

enum { MAX_CASES = 16, MAX_MUS = 32, MAX_POINT_RUNS = 16, MAX_FIT_RUNS = 2 * MAX_MUS * MAX_POINT_RUNS };

typedef struct fr_case {
    const char *name; /* the series' ("sweep" for a plain [sweep]) */
    double d, rho_ratio, vi;
} fr_case;

typedef struct mean_se {
    double mean, se;
    int n;
} mean_se;

/* The runs of one case, one mu and one kind of bed */
typedef struct fr_point {
    int kase;
    bool flat; /* the bed is frictionless (DIR/mu_flat, and DIR/mu's mu = 0) */
    double mu;
    mean_se delta_over_d, t_s, t_first_stop, rise_over_delta; /* t_s: the maximum depth's time */
    mean_se a_z, a_v, entry; /* each run's own law (run_law) */
    double seed[MAX_POINT_RUNS], dd[MAX_POINT_RUNS]; /* each run's bed seed and delta/d */
    int runs, stopped, laws;
} fr_point;

static bool same_value(double a, double b)
{
    return fabs(a - b) <= 1e-9 * fmax(fabs(a), fabs(b));
}

double idm_friction_exponents_mu(const idm_sweep_plan *exponents)
{
    for (int k = 0; k < exponents->n_runs; k++)
        if (!isnan(exponents->runs[k].mu) && exponents->runs[k].mu > 0)
            return exponents->runs[k].mu;
    return NAN;
}

/* The cases: each series of the mu plan, as its first run has it */
static int cases_of(const idm_sweep_plan *plan, fr_case *cases)
{
    int n = 0;
    for (int s = 0; s < plan->n_series && n < MAX_CASES; s++)
        for (int k = 0; k < plan->n_runs; k++)
            if (plan->runs[k].series == s) {
                const idm_sweep_run *r = &plan->runs[k];
                const char *name = plan->series_names[s]; /* [sweep.fig1]: fig1 */
                name += strncmp(name, "sweep.", 6) == 0 ? 6 : 0;
                cases[n++] = (fr_case){name, r->d, r->rho_ratio, r->vi};
                break;
            }
    return n;
}

static int by_value(const void *a, const void *b)
{
    const double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

/* The coefficients of the mu plan's runs, ascending, each once */
static int mus_of(const idm_sweep_plan *plan, double *mus)
{
    int n = 0;
    for (int k = 0; k < plan->n_runs; k++) {
        const double mu = isnan(plan->runs[k].mu) ? 0.0 : plan->runs[k].mu;
        bool known = false;
        for (int q = 0; q < n; q++)
            known |= mus[q] == mu;
        if (!known && n < MAX_MUS)
            mus[n++] = mu;
    }
    qsort(mus, (size_t)n, sizeof *mus, by_value);
    return n;
}

static mean_se mean_of(const double *v, int n)
{
    mean_se m = {NAN, NAN, 0};
    double s = 0, s2 = 0;
    for (int i = 0; i < n; i++)
        if (isfinite(v[i])) {
            s += v[i];
            m.n++;
        }
    if (m.n == 0)
        return m;
    m.mean = s / m.n;
    for (int i = 0; i < n; i++)
        if (isfinite(v[i]))
            s2 += (v[i] - m.mean) * (v[i] - m.mean);
    m.se = m.n > 1 ? sqrt(s2 / (m.n - 1) / m.n) : NAN;
    return m;
}

static bool run_of_case(const fr_case *c, const idm_run *r)
{
    return same_value(r->d, c->d) && same_value(r->rho_ratio, c->rho_ratio) && same_value(r->v_i_requested, c->vi);
}

/* A run's own force law: eq. (4.1) fitted to its z(t) as `impactdem fit`
 * fits a measured one (v_i and t_0 free, no bootstrap), on the trajectory
 * of its force_points.json (thinned to ~400 rows), made from series.csv
 * when it is missing: a campaign commits that file and not the series, so
 * the numbers stay what they were in a later checkout. out: a_z, a_v and
 * the law's v_i over the speed at the first contact (the entry's loss);
 * NaN where the run has neither file, its force_points.json holds no
 * trajectory, or the fit fails. */
static void run_law(const idm_run *r, double window, double out[3])
{
    out[0] = out[1] = out[2] = NAN;
    idm__cached_points c;
    if (idm__points_load(r, NAN, &c) != IDM_OK || c.trajectory.n == 0) {
        idm__cached_points_free(&c);
        char *path = idm__path_join(r->dir, IDM__POINTS_FILE);
        const bool there = !path || access(path, F_OK) == 0;
        free(path);
        if (there) /* a file there (another analysis's, or damaged) is never replaced */
            return;
        idm_series s;
        if (idm_series_load(r, &s) != IDM_OK)
            return;
        const idm_status st = idm__points_save(r, window, NULL, 0, NULL, 0, &s);
        idm_series_free(&s);
        if (st != IDM_OK || idm__points_load(r, NAN, &c) != IDM_OK)
            return;
    }
    const int n = c.trajectory.n;
    int *line = malloc((size_t)(n > 0 ? n : 1) * sizeof *line);
    if (line) {
        for (int k = 0; k < n; k++)
            line[k] = k + 1;
        idm_trajectory tr = {.n = n, .t = c.trajectory.t, .z = c.trajectory.z, .line = line};
        snprintf(tr.source, sizeof tr.source, "%.200s/%s", r->name, IDM__POINTS_FILE);
        idm_trajectory_fit_options o;
        idm_trajectory_fit_options_default(&o);
        o.d = r->d;
        o.mass = r->projectile_mass;
        o.rho_ratio = r->rho_ratio;
        o.gravity = r->gravity;
        o.bootstrap = 0;
        idm_trajectory_fit_result fit;
        if (idm_trajectory_fit(&tr, &o, &fit) == IDM_OK) {
            out[0] = fit.a_z.value;
            out[1] = fit.a_v.value;
            out[2] = r->v_i > 0 ? fit.v_i.value / r->v_i : NAN;
        }
        free(line);
    }
    idm__cached_points_free(&c);
}

/* One point from the runs of `set` matching (case, mu) */
static fr_point point_of(const fr_case *cases, const idm_run_set *set, int kase, bool flat, double mu, double window)
{
    fr_point p = {.kase = kase, .flat = flat, .mu = mu};
    double ts[MAX_POINT_RUNS], first[MAX_POINT_RUNS], rise[MAX_POINT_RUNS], law[3][MAX_POINT_RUNS];
    for (int i = 0; set && i < set->n && p.runs < MAX_POINT_RUNS; i++) {
        const idm_run *r = &set->runs[i];
        if (!run_of_case(&cases[kase], r) || !same_value(r->mu + 1.0, mu + 1.0))
            continue;
        p.dd[p.runs] = r->delta / r->d;
        ts[p.runs] = r->t_s;
        first[p.runs] = r->t_first_stop; /* NaN where the summary has none */
        rise[p.runs] = r->delta > 0 ? r->rise / r->delta : NAN;
        double fitted[3];
        run_law(r, window, fitted);
        for (int k = 0; k < 3; k++)
            law[k][p.runs] = fitted[k];
        p.laws += isfinite(fitted[0]) && isfinite(fitted[1]);
        p.seed[p.runs] = r->bed_seed;
        p.stopped += r->stopped;
        p.runs++;
    }
    p.delta_over_d = mean_of(p.dd, p.runs);
    p.t_s = mean_of(ts, p.runs);
    p.t_first_stop = mean_of(first, p.runs);
    p.rise_over_delta = mean_of(rise, p.runs);
    p.a_z = mean_of(law[0], p.runs);
    p.a_v = mean_of(law[1], p.runs);
    p.entry = mean_of(law[2], p.runs);
    return p;
}

/* delta(mu) of one case and kind of bed, fitted two ways over its runs: a
 * power law delta = C mu^p over mu > 0 (Uehara et al.: p = -1), and the
 * weak correction delta = delta_0 (1 + c mu) over every mu (the paper's
 * expectation); rms: of ln(fit / run) over the runs with mu > 0 for both,
 * so that they compare. The bed jackknife: each fit made again without the
 * runs of each bed seed. */
typedef struct fr_fit {
    bool power_ok, linear_ok;
    double p, p_se, p_jack;
    double c, c_se, c_jack;
    double rms_power, rms_linear;
    int n_power, n_linear, beds;
} fr_fit;

/* the two fits over the points' runs, leaving out bed seed `skip` (NaN: none) */
static void fit_once(const fr_point *pts, int n, double skip, fr_fit *f)
{
    double X[2 * MAX_FIT_RUNS], Y[MAX_FIT_RUNS], Xl[2 * MAX_FIT_RUNS], Yl[MAX_FIT_RUNS], mu_p[MAX_FIT_RUNS];
    int np = 0, nl = 0;
    for (int k = 0; k < n; k++)
        for (int j = 0; j < pts[k].runs && nl < MAX_FIT_RUNS; j++) {
            const double dd = pts[k].dd[j];
            if ((!isnan(skip) && pts[k].seed[j] == skip) || !(dd > 0))
                continue;
            Xl[2 * nl] = 1.0, Xl[2 * nl + 1] = pts[k].mu, Yl[nl++] = dd;
            if (pts[k].mu > 0) {
                X[2 * np] = 1.0, X[2 * np + 1] = log(pts[k].mu), Y[np] = log(dd);
                mu_p[np++] = pts[k].mu;
            }
        }
    idm_fit pw, li;
    /* a power law needs two coefficients above 0, the line two coefficients */
    bool two_mu = false, two_any = false;
    for (int i = 1; i < np; i++)
        two_mu |= mu_p[i] != mu_p[0];
    for (int i = 1; i < nl; i++)
        two_any |= Xl[2 * i + 1] != Xl[1];
    f->power_ok = np >= 3 && two_mu && idm_fit_ols(X, Y, np, 2, &pw) == IDM_OK;
    f->linear_ok = nl >= 3 && two_any && idm_fit_ols(Xl, Yl, nl, 2, &li) == IDM_OK && li.coef[0] > 0;
    f->n_power = np;
    f->n_linear = nl;
    f->rms_power = f->rms_linear = NAN;
    if (f->power_ok) {
        f->p = pw.coef[1];
        f->p_se = pw.se[1];
        f->rms_power = sqrt(pw.rss / np);
    }
    if (f->linear_ok) { /* c = b / a, its variance by the delta method */
        const double a = li.coef[0], b = li.coef[1];
        f->c = b / a;
        f->c_se = sqrt(li.cov[1][1] / (a * a) + b * b * li.cov[0][0] / (a * a * a * a) -
                       2 * b * li.cov[0][1] / (a * a * a));
        double s = 0;
        int m = 0;
        for (int i = 0; i < np; i++) {
            const double model = a + b * mu_p[i];
            if (model > 0) {
                s += (log(model) - Y[i]) * (log(model) - Y[i]);
                m++;
            }
        }
        f->rms_linear = m ? sqrt(s / m) : NAN;
    }
}

static fr_fit fit_delta(const fr_point *pts, int n)
{
    fr_fit f;
    memset(&f, 0, sizeof f);
    f.p_jack = f.c_jack = NAN;
    fit_once(pts, n, NAN, &f);
    double seeds[MAX_POINT_RUNS];
    int ns = 0;
    for (int k = 0; k < n; k++)
        for (int j = 0; j < pts[k].runs; j++) {
            bool known = false;
            for (int q = 0; q < ns; q++)
                known |= seeds[q] == pts[k].seed[j];
            if (!known && ns < MAX_POINT_RUNS && isfinite(pts[k].seed[j]))
                seeds[ns++] = pts[k].seed[j];
        }
    f.beds = ns;
    if (ns < 2)
        return f;
    double ps[MAX_POINT_RUNS], cs[MAX_POINT_RUNS], pm = 0, cm = 0;
    bool p_ok = f.power_ok, c_ok = f.linear_ok;
    for (int q = 0; q < ns; q++) {
        fr_fit g;
        memset(&g, 0, sizeof g);
        fit_once(pts, n, seeds[q], &g);
        p_ok &= g.power_ok;
        c_ok &= g.linear_ok;
        ps[q] = g.p, cs[q] = g.c;
        pm += g.p / ns, cm += g.c / ns;
    }
    double sp = 0, sc = 0;
    for (int q = 0; q < ns; q++) {
        sp += (ps[q] - pm) * (ps[q] - pm);
        sc += (cs[q] - cm) * (cs[q] - cm);
    }
    if (p_ok)
        f.p_jack = sqrt((ns - 1.0) / ns * sp);
    if (c_ok)
        f.c_jack = sqrt((ns - 1.0) / ns * sc);
    return f;
}

/* ----------------------------------------------------------- writing */

static void num(FILE *f, double v, double se)
{
    if (!isfinite(v))
        fprintf(f, "–");
    else if (isfinite(se))
        fprintf(f, "%.4g ± %.2g", v, se);
    else
        fprintf(f, "%.4g", v);
}

static void estimate(FILE *f, const idm_estimate *e)
{
    if (!e->ok) {
        fprintf(f, "– (%s)", e->reason);
        return;
    }
    num(f, e->value, e->se);
    if (isfinite(e->se_jackknife))
        fprintf(f, " (bed jackknife ± %.2g)", e->se_jackknife);
    fprintf(f, ", n = %d", e->n);
}

/* The frictional beds' packing against mu. The beds are not committed (a
 * new checkout makes one again only when a run needs it), so what each bed
 * measured is kept in DIR/mu/bed_packing.csv: a bed on disk is measured and
 * its row rewritten, an absent one keeps the row it had. */
typedef struct bed_packing {
    double mu, phi, z;
    int grains;
    bool known;
} bed_packing;

static void packing_path(char *path, size_t size, const char *dir)
{
    snprintf(path, size, "%.4000s/%s/bed_packing.csv", dir, idm_friction_part_names[IDM_FRICTION_MU]);
}

/* The rows of bed_packing.csv for the plan's beds (by tag); a row that does
 * not parse is ignored, so a damaged file costs the absent beds' rows only. */
static void packing_read(const char *dir, const idm_sweep_plan *plan, bed_packing *rows)
{
    char path[4200], line[512];
    packing_path(path, sizeof path, dir);
    FILE *f = fopen(path, "r");
    if (!f)
        return;
    while (fgets(line, sizeof line, f)) {
        char tag[64];
        bed_packing r = {.known = true};
        if (sscanf(line, "%63[^,],%lf,%d,%lf,%lf", tag, &r.mu, &r.grains, &r.phi, &r.z) != 5)
            continue; /* the header, or damage */
        for (int b = 0; b < plan->n_beds; b++)
            if (strcmp(plan->beds[b].tag, tag) == 0)
                rows[b] = r;
    }
    fclose(f);
}

static idm_status packing_write(const char *dir, const idm_sweep_plan *plan, const bed_packing *rows)
{
    char path[4200], tmp[4300];
    FILE *f;
    packing_path(path, sizeof path, dir);
    idm_status st = idm__temp_fopen(path, "bed packing record", tmp, sizeof tmp, &f);
    if (st != IDM_OK)
        return st;
    fprintf(f, "bed,mu,grains,packing_fraction,coordination\n");
    for (int b = 0; b < plan->n_beds; b++)
        if (rows[b].known)
            fprintf(f, "%s,%.17g,%d,%.17g,%.17g\n", plan->beds[b].tag, rows[b].mu, rows[b].grains, rows[b].phi,
                    rows[b].z);
    /* the rows of beds the plan no longer has stay as they were */
    FILE *old = fopen(path, "r");
    char line[512];
    while (old && fgets(line, sizeof line, old)) {
        char tag[64];
        bool planned = sscanf(line, "%63[^,],", tag) != 1 || strcmp(tag, "bed") == 0;
        for (int b = 0; b < plan->n_beds && !planned; b++)
            planned = strcmp(plan->beds[b].tag, tag) == 0;
        if (!planned)
            fputs(line, f);
    }
    if (old)
        fclose(old);
    return idm__temp_fclose_commit(f, tmp, path, "bed packing record");
}

static idm_status packing_table(FILE *f, const char *dir, const idm_sweep_plan *plan)
{
    bed_packing *rows = calloc((size_t)plan->n_beds + 1, sizeof *rows);
    if (!rows)
        return idm_fail(IDM_ERR_MEMORY, "out of memory for the bed packing table");
    packing_read(dir, plan, rows);
    int measured = 0, shown = 0;
    for (int b = 0; b < plan->n_beds; b++) {
        char path[4400];
        snprintf(path, sizeof path, "%.4000s/%s/beds/bed-%s.h5", dir, idm_friction_part_names[IDM_FRICTION_MU],
                 plan->beds[b].tag);
        idm_bed bed;
        if (access(path, R_OK) != 0 || idm_bed_load(&bed, path) != IDM_OK)
            continue;
        rows[b] = (bed_packing){bed.params.friction.mu, bed.props.packing_fraction, bed.props.coordination, bed.n,
                                true};
        measured++;
        idm_bed_free(&bed);
    }
    fprintf(f, "## The frictional beds\n\nEach bed of `mu/beds` as `idm_bed_measure` found it (`mu/bed_packing.csv` "
               "keeps it for a checkout without the beds): bulk packing fraction φ and grain-grain contacts per grain "
               "z (rattlers included).\n\n| bed | μ | grains | φ | z |\n|---|---|---|---|---|\n");
    for (int b = 0; b < plan->n_beds; b++)
        if (rows[b].known) {
            fprintf(f, "| %s | %g | %d | %.4f | %.3f |\n", plan->beds[b].tag, rows[b].mu, rows[b].grains, rows[b].phi,
                    rows[b].z);
            shown++;
        }
    if (!shown)
        fprintf(f, "| (no bed prepared yet) | | | | |\n");
    fprintf(f, "\n");
    idm_status st = measured ? packing_write(dir, plan, rows) : IDM_OK;
    free(rows);
    return st;
}

static idm_status write_delta_figure(const char *dir, const fr_case *cases, int n_cases, const fr_point *pts, int n)
{
    char path[4200], tmp[4300];
    FILE *c;
    snprintf(path, sizeof path, "%.4100s/delta_mu.csv", dir);
    idm_status st = idm__temp_fopen(path, "figure data", tmp, sizeof tmp, &c);
    if (st != IDM_OK)
        return st;
    fprintf(c, "case,beds,mu,runs,delta_over_d,delta_over_d_se,t_s,t_s_se,rise_over_delta,rise_over_delta_se,"
               "a_z,a_z_se,a_v,a_v_se,law_vi_over_vi,law_vi_over_vi_se,t_first_stop,t_first_stop_se\n");
    for (int k = 0; k < n; k++) {
        const fr_point *p = &pts[k];
        if (p->runs)
            fprintf(c, "%s,%s,%.6g,%d,%.6g,%.3g,%.6g,%.3g,%.6g,%.3g,%.6g,%.3g,%.6g,%.3g,%.6g,%.3g,%.6g,%.3g\n",
                    cases[p->kase].name, p->flat ? "frictionless" : "frictional", p->mu, p->runs,
                    p->delta_over_d.mean, p->delta_over_d.se, p->t_s.mean, p->t_s.se, p->rise_over_delta.mean,
                    p->rise_over_delta.se, p->a_z.mean, p->a_z.se, p->a_v.mean, p->a_v.se, p->entry.mean, p->entry.se,
                    p->t_first_stop.mean, p->t_first_stop.se);
    }
    if ((st = idm__temp_fclose_commit(c, tmp, path, "figure data")) != IDM_OK)
        return st;
    snprintf(path, sizeof path, "%.4100s/delta_mu.gp", dir);
    if ((st = idm__temp_fopen(path, "gnuplot script", tmp, sizeof tmp, &c)) != IDM_OK)
        return st;
    fprintf(c, "# gnuplot script written by impactdem reproduce; run: gnuplot delta_mu.gp\n"
               "set terminal pngcairo size 1500,900\nset output 'delta_mu.png'\nset datafile separator ','\n"
               "set multiplot layout 2,3\nset xlabel '{/Symbol m}'\nset grid\nset key top right\n"
               "set offsets graph 0.05, graph 0.05, graph 0.1, graph 0.1\ncases = '");
    for (int k = 0; k < n_cases; k++)
        fprintf(c, "%s%s", k ? " " : "", cases[k].name);
    fprintf(c, "'\nkinds = 'frictional frictionless'\n"
               "sel(k, b, col) = (strcol(1) eq word(cases, k) && strcol(2) eq word(kinds, b)) ? column(col) : NaN\n"
               "set ylabel '{/Symbol d}/d'\n"
               "plot for [k=1:words(cases)] for [b=1:2] 'delta_mu.csv' every ::1 using (sel(k, b, 3)):5:6 "
               "with yerrorlines title word(cases, k).', '.word(kinds, b).' beds'\n"
               "set ylabel 't_s (ms)'\n"
               "plot for [k=1:words(cases)] for [b=1:2] 'delta_mu.csv' every ::1 using (sel(k, b, 3)):(1e3*$17):(1e3*$18) "
               "with yerrorlines title word(cases, k).', '.word(kinds, b).' beds, first stop', \\\n"
               "     for [k=1:words(cases)] for [b=1:2] 'delta_mu.csv' every ::1 using (sel(k, b, 3)):(1e3*$7) "
               "with points pt 6 lc 'black' notitle\n"
               "set ylabel 'rise / {/Symbol d}'\n"
               "plot for [k=1:words(cases)] for [b=1:2] 'delta_mu.csv' every ::1 using (sel(k, b, 3)):9:10 "
               "with yerrorlines title word(cases, k).', '.word(kinds, b).' beds'\n"
               "set ylabel 'a_z of the run''s own law (F_z)'\n"
               "plot for [k=1:words(cases)] for [b=1:2] 'delta_mu.csv' every ::1 using (sel(k, b, 3)):11:12 "
               "with yerrorlines title word(cases, k).', '.word(kinds, b).' beds'\n"
               "set ylabel 'a_v of the run''s own law (F_v)'\n"
               "plot for [k=1:words(cases)] for [b=1:2] 'delta_mu.csv' every ::1 using (sel(k, b, 3)):13:14 "
               "with yerrorlines title word(cases, k).', '.word(kinds, b).' beds'\n"
               "unset multiplot\n");
    return idm__temp_fclose_commit(c, tmp, path, "gnuplot script");
}

static void part1(FILE *f, const fr_case *cases, int n_cases, const fr_point *pts, int n)
{
    fprintf(f, "## 1. δ/d and t_s against μ\n\nMean ± standard error over the beds (their seeds); a run cut by "
               "impact.max_time before the stop rule counts with its depth at the cut (*stopped* says how many "
               "stopped). t_s is the time of the maximum depth, the first stop that of the first v <= 0 (interpolated; "
               "docs/analysis.md): where they differ, the projectile crept on after it had stopped and the bed "
               "settled under it. Data: `delta_mu.csv`, figure `delta_mu.png` (`delta_mu.gp`; open circles t_s).\n\n"
               "| case | beds | μ | runs (stopped) | δ/d | t_s (ms) | first stop (ms) | rise/δ |\n"
               "|---|---|---|---|---|---|---|---|\n");
    for (int k = 0; k < n; k++) {
        const fr_point *p = &pts[k];
        fprintf(f, "| %s | %s | %g | %d (%d) | ", cases[p->kase].name, p->flat ? "frictionless" : "frictional",
                p->mu, p->runs, p->stopped);
        num(f, p->delta_over_d.mean, p->delta_over_d.se);
        fprintf(f, " | ");
        num(f, 1e3 * p->t_s.mean, 1e3 * p->t_s.se);
        fprintf(f, " | ");
        num(f, 1e3 * p->t_first_stop.mean, 1e3 * p->t_first_stop.se);
        fprintf(f, " | ");
        num(f, p->rise_over_delta.mean, p->rise_over_delta.se);
        fprintf(f, " |\n");
    }
    fprintf(f, "\n### δ(μ): δ ∝ 1/μ or a weak correction?\n\nTwo least-squares fits over each case's runs: "
               "ln δ = ln C + p ln μ over μ > 0 (Uehara et al. propose p = −1) and δ = δ_0 (1 + c μ) over every μ "
               "(the paper's \"weak correction\"); ± the standard error of the fit, then the bed jackknife (each fit "
               "again without each bed seed's runs); rms of ln(fit/run) over the runs with μ > 0 for both.\n\n"
               "| case | beds | p | (p + 1)/SE | c | rms power | rms linear |\n|---|---|---|---|---|---|---|\n");
    for (int kase = 0; kase < n_cases; kase++)
        for (int flat = 0; flat < 2; flat++) {
            fr_point sel[MAX_MUS];
            int m = 0;
            for (int k = 0; k < n && m < MAX_MUS; k++) /* mu = 0 (a frictionless bed) belongs to both */
                if (pts[k].kase == kase && (pts[k].flat == (flat == 1) || pts[k].mu == 0))
                    sel[m++] = pts[k];
            const fr_fit ft = fit_delta(sel, m);
            fprintf(f, "| %s | %s | ", cases[kase].name, flat ? "frictionless" : "frictional");
            if (ft.power_ok) {
                num(f, ft.p, ft.p_se);
                if (isfinite(ft.p_jack))
                    fprintf(f, " (± %.2g)", ft.p_jack);
                fprintf(f, " | %.3g | ", (ft.p + 1.0) / fmax(ft.p_se, isfinite(ft.p_jack) ? ft.p_jack : 0));
            } else {
                fprintf(f, "– (the power law needs runs at two coefficients above 0: %d runs) | – | ",
                        ft.n_power);
            }
            if (ft.linear_ok) {
                num(f, ft.c, ft.c_se);
                if (isfinite(ft.c_jack))
                    fprintf(f, " (± %.2g)", ft.c_jack);
            } else {
                fprintf(f, "– (%d runs)", ft.n_linear);
            }
            fprintf(f, " | ");
            num(f, ft.rms_power, NAN);
            fprintf(f, " | ");
            num(f, ft.rms_linear, NAN);
            fprintf(f, " |\n");
        }
    fprintf(f, "\n(p + 1)/SE: how many standard errors (the larger of the fit's and the jackknife's) p lies from "
               "Uehara et al.'s −1. δ(0) is finite (the first row of each case), which no power law of μ with p < 0 "
               "has: 1/μ can at most describe the frictional range.\n\n");
}

/* delta/d of point p's run on bed seed `seed` (NaN if it has none) */
static double dd_of_seed(const fr_point *p, double seed)
{
    for (int i = 0; p && i < p->runs; i++)
        if (p->seed[i] == seed)
            return p->dd[i];
    return NAN;
}

static const fr_point *find_point(const fr_point *pts, int n, int kase, bool flat, double mu)
{
    for (int k = 0; k < n; k++)
        if (pts[k].kase == kase && pts[k].flat == flat && same_value(pts[k].mu + 1.0, mu + 1.0))
            return &pts[k];
    return NULL;
}

/* Friction's effect on delta split in two, per bed seed (a frictional bed
 * and the frictionless one of the same seed come from the same rain, so
 * the ratios are paired, not independent): the contacts' alone,
 * delta(frictionless bed, mu) / delta(0), and the packing's at that mu,
 * delta(frictional bed, mu) / delta(frictionless bed, mu); their product
 * is the whole, delta(frictional bed, mu) / delta(0). Mean ± sd/sqrt(n)
 * over the seeds with all three runs. */
static void packing_and_contacts(FILE *f, const fr_case *cases, int n_cases, const fr_point *pts, int n)
{
    fprintf(f, "### The packing's effect apart from the contacts'\n\nPer bed seed (the frictional and the frictionless "
               "bed of a seed come from the same rain), mean ± standard error over the seeds that have all three "
               "runs: the contacts' effect alone, δ(frictionless bed, μ)/δ(0); the packing's at that μ, δ(frictional "
               "bed, μ)/δ(frictionless bed, μ); their product, the whole of friction's, δ(frictional bed, μ)/δ(0); "
               "and the packing's share of it, the seeds' mean ln(packing) over their mean ln(whole) (± the seed "
               "jackknife; negative where the looser frictional packing works against the contacts).\n\n"
               "| case | μ | seeds | contacts alone | packing | whole | packing's share |\n|---|---|---|---|---|---|---|\n");
    int rows = 0;
    for (int kase = 0; kase < n_cases; kase++) {
        const fr_point *zero = find_point(pts, n, kase, false, 0.0);
        for (int k = 0; k < n; k++) {
            const fr_point *rough = &pts[k];
            if (rough->kase != kase || rough->flat || !(rough->mu > 0))
                continue;
            const fr_point *flat = find_point(pts, n, kase, true, rough->mu);
            double contacts[MAX_POINT_RUNS], packing[MAX_POINT_RUNS], whole[MAX_POINT_RUNS];
            double ln_packing = 0, ln_whole = 0;
            int m = 0;
            for (int i = 0; i < rough->runs; i++) {
                const double d0 = dd_of_seed(zero, rough->seed[i]), dc = dd_of_seed(flat, rough->seed[i]);
                if (!(d0 > 0 && dc > 0 && rough->dd[i] > 0))
                    continue;
                contacts[m] = dc / d0;
                packing[m] = rough->dd[i] / dc;
                whole[m] = rough->dd[i] / d0;
                ln_packing += log(packing[m]);
                ln_whole += log(whole[m]);
                m++;
            }
            if (m == 0)
                continue;
            const mean_se c = mean_of(contacts, m), pk = mean_of(packing, m), w = mean_of(whole, m);
            /* the share: a ratio of the seeds' mean logs (a seed whose whole is
             * near 1 would make its own ratio blow up), its error the seed
             * jackknife */
            mean_se sh = {ln_whole != 0 ? ln_packing / ln_whole : NAN, NAN, m};
            if (m > 1 && isfinite(sh.mean)) {
                double s2 = 0;
                for (int q = 0; q < m; q++) {
                    const double lp = ln_packing - log(packing[q]), lw = ln_whole - log(whole[q]);
                    const double t = lp / lw - sh.mean;
                    s2 += t * t;
                }
                sh.se = sqrt((m - 1.0) / m * s2);
            }
            fprintf(f, "| %s | %g | %d | ", cases[kase].name, rough->mu, m);
            num(f, c.mean, c.se);
            fprintf(f, " | ");
            num(f, pk.mean, pk.se);
            fprintf(f, " | ");
            num(f, w.mean, w.se);
            fprintf(f, " | ");
            num(f, sh.mean, sh.se);
            fprintf(f, " |\n");
            rows++;
        }
    }
    if (!rows)
        fprintf(f, "| (no seed has runs at μ = 0 and on both beds at a μ > 0 yet) | | | | | | |\n");
    fprintf(f, "\n");
}

/* An estimate's error for a comparison: the larger of its fit's and its
 * bed jackknife's */
static double comparison_se(const idm_estimate *e)
{
    return isfinite(e->se_jackknife) && e->se_jackknife > e->se ? e->se_jackknife : e->se;
}

/* The change from mu = 0 to mu and how many standard errors it is; the
 * halves run on different beds, so their errors add in quadrature. NaN
 * where either is undetermined. */
static double change_of(const idm_estimate *plain, const idm_estimate *rough, double *in_se)
{
    *in_se = NAN;
    if (!plain->ok || !rough->ok)
        return NAN;
    const double d = rough->value - plain->value;
    const double se = hypot(comparison_se(plain), comparison_se(rough));
    if (se > 0)
        *in_se = d / se;
    return d;
}

/* Whether friction moves an exponent toward an experiments' value */
static void toward(FILE *f, const char *name, const idm_estimate *plain, const idm_estimate *rough, double target,
                   const char *target_text)
{
    double in_se;
    const double d = change_of(plain, rough, &in_se);
    if (!isfinite(d)) {
        fprintf(f, "%s: undetermined until both halves determine it", name);
        return;
    }
    const bool closer = fabs(rough->value - target) < fabs(plain->value - target);
    fprintf(f, "%s moves from %.4g to %.4g, %s %s", name, plain->value, rough->value, closer ? "toward" : "away from",
            target_text);
    if (isfinite(in_se))
        fprintf(f, " (%+.2g standard errors)", in_se);
}

static void parts234(FILE *f, double mu, const idm_analysis *plain, const idm_analysis *rough)
{
    fprintf(f, "## 2. Eq. (2.1) at μ = %g beside μ = 0\n\nThe runs of `exponents` (the same grid at both), analysed "
               "as the paper scale's (docs/analysis.md); figures in `exponents/mu0/` and `exponents/mu%g/`. The "
               "experiments the paper cites give α ≈ 1/3 and β ≈ 1/2. The change is μ = %g's value less μ = 0's, "
               "in standard errors of the difference (each half's larger of its fit's and its bed jackknife's "
               "error, added in quadrature: the halves run on different beds).\n\n| quantity | μ = 0 | μ = %g | "
               "change |\n|---|---|---|---|\n",
            mu, mu, mu, mu);
    const struct {
        const char *name;
        size_t off;
    } rows[] = {
        {"α (δ/d against H/d)", offsetof(idm_analysis, alpha)},
        {"β (against ρ/ρ_g)", offsetof(idm_analysis, beta)},
        {"A", offsetof(idm_analysis, A)},
        {"a_z of eq. (4.2) (F_z)", offsetof(idm_analysis, a_z)},
        {"a_v of eq. (4.2) (F_v)", offsetof(idm_analysis, a_v)},
        {"d_1/d", offsetof(idm_analysis, d1_over_d)},
        {"t_s/τ_z plateau (the maximum depth's time)", offsetof(idm_analysis, ts_plateau)},
        {"first stop/τ_z plateau (first v ≤ 0)", offsetof(idm_analysis, first_stop_plateau)},
        {"t_99/τ_z plateau (depth first at 0.99 δ)", offsetof(idm_analysis, t99_plateau)},
    };
    for (size_t k = 0; k < sizeof rows / sizeof rows[0]; k++) {
        fprintf(f, "| %s | ", rows[k].name);
        estimate(f, (const idm_estimate *)((const char *)plain + rows[k].off));
        fprintf(f, " | ");
        const idm_estimate *r = (const idm_estimate *)((const char *)rough + rows[k].off);
        estimate(f, r);
        double in_se;
        const double d = change_of((const idm_estimate *)((const char *)plain + rows[k].off), r, &in_se);
        if (isfinite(d) && isfinite(in_se))
            fprintf(f, " | %+.3g (%+.2g) |\n", d, in_se);
        else if (isfinite(d))
            fprintf(f, " | %+.3g |\n", d);
        else
            fprintf(f, " | – |\n");
    }
    fprintf(f, "\nAgainst the experiments: ");
    toward(f, "α", &plain->alpha, &rough->alpha, 1.0 / 3, "1/3");
    fprintf(f, "; ");
    toward(f, "β", &plain->beta, &rough->beta, 0.5, "1/2");
    fprintf(f, ".\n");
    fprintf(f, "\n## 3. The rise at the end against μ\n\nThe paper puts the rise of the sphere at the end of a run "
               "down to the absence of static friction. rise/δ per μ is in the table of part 1; over the "
               "`exponents` runs, the share of runs rising by at least %g %% of δ:\n\n| μ | runs | rising share | "
               "median rise/δ |\n|---|---|---|---|\n",
            100 * IDM_ANALYSIS_RISE_THRESHOLD);
    const idm_analysis *as[2] = {plain, rough};
    for (int k = 0; k < 2; k++) {
        fprintf(f, "| %g | %d | ", k ? mu : 0.0, as[k]->rise_runs);
        num(f, as[k]->rising_share, as[k]->rising_share_se);
        fprintf(f, " | ");
        num(f, as[k]->rise_median, NAN);
        fprintf(f, " |\n");
    }
    fprintf(f, "\n## 4. Where frictional dissipation enters\n\nThe force decomposition F = F_z(z) + m v²/d_1 "
               "(figs. 4-6) at both μ is in the table of part 2: a change of a_z (the depth-dependent force) "
               "with μ puts the frictional dissipation in F_z, one of a_v (or d_1) in F_v, the inertial drag.\n\n");
}

/* Part 4 against mu: each part 1 run's own law (run_law) */
static void laws_table(FILE *f, const fr_case *cases, const fr_point *pts, int n)
{
    fprintf(f, "### Each run's own law against μ\n\nEq. (4.1), m z'' = m g − k z − m z'²/d_1, fitted to each part 1 "
               "run's z(t) as `impactdem fit` fits a measured trajectory (v_i and t_0 free; docs/fit.md), on the "
               "trajectory of the run's `force_points.json`; a_z = k R d/(m g), a_v = R d/d_1 (R = ρ/ρ_g), mean ± "
               "standard error over the beds, and the law's v_i over the speed at the first contact (what the "
               "entry takes). One trajectory's law is not eq. (4.2): its a_z and a_v move with v_i/V even without "
               "friction (docs/results.md), so compare them across μ within a case. Data: `delta_mu.csv`, figure "
               "`delta_mu.png`.\n\n"
               "| case | beds | μ | runs (fitted) | a_z | a_v | law v_i / v_i |\n|---|---|---|---|---|---|---|\n");
    for (int k = 0; k < n; k++) {
        const fr_point *p = &pts[k];
        if (!p->runs)
            continue;
        fprintf(f, "| %s | %s | %g | %d (%d) | ", cases[p->kase].name, p->flat ? "frictionless" : "frictional",
                p->mu, p->runs, p->laws);
        num(f, p->a_z.mean, p->a_z.se);
        fprintf(f, " | ");
        num(f, p->a_v.mean, p->a_v.se);
        fprintf(f, " | ");
        num(f, p->entry.mean, p->entry.se);
        fprintf(f, " |\n");
    }
    fprintf(f, "\n");
}

/* a/b with its standard error, a and b taken as independent (NaN where either is undetermined) */
static mean_se ratio_of(mean_se a, mean_se b)
{
    mean_se r = {NAN, NAN, 0};
    if (!isfinite(a.mean) || !isfinite(b.mean) || b.mean == 0)
        return r;
    r.mean = a.mean / b.mean;
    if (isfinite(a.se) && isfinite(b.se) && a.mean != 0)
        r.se = fabs(r.mean) * hypot(a.se / a.mean, b.se / b.mean);
    return r;
}

/* Eq. (4.2)'s first stop over tau_z with (a_z, a_v), its mean over the
 * v_i/V of the runs `a` averages its first-stop plateau over (NaN if the
 * law is undetermined or none solves). In the units of tau_z and V the
 * equation is u' = 1 - a_z zeta - a_v u^2 (model.h). */
static double model_plateau(const idm_analysis *a, double a_z, double a_v)
{
    const idm_model m = {.d = 1, .rho_ratio = 1, .gravity = 1, .a_z = a_z, .a_v = a_v};
    if (idm_model_validate(&m) != IDM_OK)
        return NAN;
    double sum = 0;
    int n = 0;
    for (int i = 0; i < a->runs; i++) {
        idm_model_result r;
        if (a->v_i_over_V[i] > a->options.plateau_onset && isfinite(a->t_first_over_tau_z[i]) &&
            idm_model_solve(&m, a->v_i_over_V[i], &r) == IDM_OK) {
            sum += r.t_s;
            n++;
        }
    }
    return n ? sum / n : NAN;
}

/* Part 4's answer: how much each term of each case's law grows from mu = 0
 * to the largest mu, and whether the laws' change at the exponents' mu
 * predicts the shorter stop measured in part 2. */
static void law_changes(FILE *f, const fr_case *cases, int n_cases, const fr_point *pts, int n, double mu_max,
                        double mu, const idm_analysis *plain, const idm_analysis *rough)
{
    fprintf(f, "### What friction changes in the law\n\nEach case's law at μ = %g over its law at μ = 0 (the table "
               "above; each ratio's error from its two points' standard errors, a_z and a_v taken as independent), "
               "and a_v's ratio less a_z's in standard errors of the difference: friction stiffens the depth force "
               "F_z and the inertial drag F_v alike where that is within 2, and the larger one more beyond.\n\n"
               "| case | beds | a_z(μ)/a_z(0) | a_v(μ)/a_v(0) | a_v's less a_z's | stiffens more |\n"
               "|---|---|---|---|---|---|\n",
            mu_max);
    for (int kase = 0; kase < n_cases && mu_max > 0; kase++)
        for (int flat = 0; flat < 2; flat++) {
            const fr_point *zero = find_point(pts, n, kase, false, 0.0), *top = find_point(pts, n, kase, flat, mu_max);
            if (!zero || !top || !top->runs)
                continue;
            const mean_se rz = ratio_of(top->a_z, zero->a_z), rv = ratio_of(top->a_v, zero->a_v);
            const double se = hypot(rz.se, rv.se), z = se > 0 ? (rv.mean - rz.mean) / se : NAN;
            fprintf(f, "| %s | %s | ", cases[kase].name, flat ? "frictionless" : "frictional");
            num(f, rz.mean, rz.se);
            fprintf(f, " | ");
            num(f, rv.mean, rv.se);
            if (isfinite(z))
                fprintf(f, " | %+.2g | %s |\n", z, z >= 2 ? "F_v" : z <= -2 ? "F_z" : "neither (alike)");
            else
                fprintf(f, " | – | – |\n");
        }
    fprintf(f, "\nThe stop: eq. (4.2) with each case's law on frictional beds at μ = 0 and at μ = %g, solved to its "
               "first stop (v = 0) at the v_i/V of the μ = %g runs whose first-stop plateau part 2 gives (mean "
               "over those runs: the same speeds for both laws), against the plateaus' ratio. One trajectory's "
               "law is not eq. (4.2) and its t_s/τ_z is not the plateau's; its change with μ is what is "
               "compared.\n\n"
               "| case | t_s/τ_z, μ = 0 | t_s/τ_z, μ = %g | ratio |\n|---|---|---|---|\n",
            mu, mu, mu);
    for (int kase = 0; kase < n_cases; kase++) {
        const fr_point *zero = find_point(pts, n, kase, false, 0.0), *at = find_point(pts, n, kase, false, mu);
        if (!zero || !at || !at->runs || mu == 0)
            continue;
        const double t0 = model_plateau(rough, zero->a_z.mean, zero->a_v.mean);
        const double t1 = model_plateau(rough, at->a_z.mean, at->a_v.mean);
        fprintf(f, "| %s, its law | ", cases[kase].name);
        num(f, t0, NAN);
        fprintf(f, " | ");
        num(f, t1, NAN);
        fprintf(f, " | ");
        num(f, t0 > 0 ? t1 / t0 : NAN, NAN);
        fprintf(f, " |\n");
    }
    const idm_estimate *pe = &plain->first_stop_plateau, *re = &rough->first_stop_plateau;
    const mean_se p = {pe->ok ? pe->value : NAN, comparison_se(pe), pe->n};
    const mean_se r = {re->ok ? re->value : NAN, comparison_se(re), re->n};
    const mean_se measured = ratio_of(r, p);
    fprintf(f, "| `exponents`, measured | ");
    num(f, p.mean, p.se);
    fprintf(f, " | ");
    num(f, r.mean, r.se);
    fprintf(f, " | ");
    num(f, measured.mean, measured.se);
    fprintf(f, " |\n\n(measured: the larger of each plateau's standard error and its bed jackknife's)\n\n");
}

idm_status idm_friction_report_write(const idm_friction_report *in)
{
    fr_case cases[MAX_CASES];
    double mus[MAX_MUS];
    const int n_cases = cases_of(in->plans[IDM_FRICTION_MU], cases);
    const int n_mus = mus_of(in->plans[IDM_FRICTION_MU], mus);
    /* part 1's points: frictional beds (DIR/mu, every mu), frictionless ones (DIR/mu_flat, and DIR/mu's mu = 0) */
    fr_point *pts = malloc((size_t)(2 * MAX_CASES * MAX_MUS) * sizeof *pts);
    if (!pts)
        return idm_fail(IDM_ERR_MEMORY, "out of memory for the friction report");
    int n = 0;
    for (int kase = 0; kase < n_cases; kase++)
        for (int flat = 0; flat < 2; flat++)
            for (int m = 0; m < n_mus; m++) {
                if (flat && mus[m] == 0)
                    continue; /* one point: the frictional table's first */
                const idm_run_set *set = flat ? in->flat_runs : in->mu_runs;
                pts[n++] = point_of(cases, set, kase, flat, mus[m], in->window);
            }
    idm_status st = write_delta_figure(in->dir, cases, n_cases, pts, n);
    char path[4200], tmp[4300];
    FILE *f = NULL;
    snprintf(path, sizeof path, "%.4100s/REPORT.md", in->dir);
    if (st == IDM_OK)
        st = idm__temp_fopen(path, "report", tmp, sizeof tmp, &f);
    if (st != IDM_OK) {
        free(pts);
        return st;
    }
    fprintf(f, "# Friction and rotation: what μ does to the paper's results (scale `%s`)\n\n", in->scale);
    if (in->report_only)
        fprintf(f, "**Partial**: written with --report-only over the runs finished so far.\n\n");
    const idm_friction_params *law = &in->plans[IDM_FRICTION_MU]->params.friction;
    fprintf(f, "impactdem %s. Plans: `mu/plan.ini`, `mu_flat/plan.ini`, `exponents/plan.ini` (docs/friction/plan.md). "
               "Friction: the plans' law (by default Hertz normal, Mindlin tangential with history, "
               "μ_wall = μ_projectile = μ, docs/model.md), a new contact's history %s and, on a slip, %s.\n\n"
               "| part | runs | done | failed | pending |\n|---|---|---|---|---|\n",
            IDM_VERSION_STRING,
            law->interpolate_start ? "from the moment the surfaces met" : "moved by a whole first step (LAMMPS's rule)",
            law->reset_with_dashpot ? "set where spring and dashpot give the limit (Luding's reset, LAMMPS's)"
                                    : "the spring held inside the Coulomb limit");
    for (int k = 0; k < IDM_FRICTION_PARTS; k++)
        fprintf(f, "| %s | %d | %d | %d | %d |\n", idm_friction_part_names[k], in->plans[k]->n_runs,
                in->states[k]->done, in->states[k]->failed, in->states[k]->pending);
    fprintf(f, "\n");
    const idm_run_set *made[4];
    int n_made = 0;
    const idm_run_set *all[4] = {in->mu_runs, in->flat_runs, in->exponents_runs[0], in->exponents_runs[1]};
    for (int k = 0; k < 4; k++)
        if (all[k])
            made[n_made++] = all[k];
    idm__report_commits(f, made, n_made);
    if (in->cost_text)
        fprintf(f, "## What this scale gives up\n\n%s\n\n", in->cost_text);
    if ((st = packing_table(f, in->dir, in->plans[IDM_FRICTION_MU])) != IDM_OK) {
        idm__temp_abandon(f, tmp);
        free(pts);
        return st;
    }
    part1(f, cases, n_cases, pts, n);
    packing_and_contacts(f, cases, n_cases, pts, n);
    parts234(f, in->exponents_mu, in->plain, in->rough);
    laws_table(f, cases, pts, n);
    law_changes(f, cases, n_cases, pts, n, n_mus ? mus[n_mus - 1] : 0, in->exponents_mu, in->plain, in->rough);
    free(pts);
    return idm__temp_fclose_commit(f, tmp, path, "report");
}
