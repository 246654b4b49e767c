/* The dry run: a plan's beds and runs, the state of each in an output
 * folder, and what is left to do, estimated and as measured on the runs
 * done (sweep.h, docs/sweeps.md). */
#include "impactdem/sweep.h"

#include <cJSON.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

#include "core/fail.h"
#include "impactdem/bed.h"
#include "io/file_rules.h"
#include "run/run_folder.h"
#include "run/sweep_internal.h"
#include "util/median.h"

/* ------------------------------------------------------------ dry run */

static bool file_exists(const char *dir, const char *sub, const char *name, const char *file)
{
    char path[4096];
    snprintf(path, sizeof path, "%s/%s/%s%s", dir, sub, name, file);
    struct stat sb;
    return stat(path, &sb) == 0;
}

/* The bed tag a finished run's summary.json names ("" if unreadable): a run
 * done under other bed rules keeps the bed it ran on. */
static void done_on_bed(const char *dir, const char *name, char *tag, size_t size)
{
    char path[4096], text[8192];
    tag[0] = '\0';
    snprintf(path, sizeof path, "%s/runs/%s/summary.json", dir, name);
    FILE *f = idm__input_fopen(path, "run summary");
    if (!f)
        return;
    size_t len = fread(text, 1, sizeof text - 1, f);
    fclose(f);
    text[len] = '\0';
    const char *b = strstr(text, "/bed-");
    const char *e = b ? strstr(b, ".h5\"") : NULL;
    if (b && e && (size_t)(e - b - 5) < size)
        snprintf(tag, size, "%.*s", (int)(e - b - 5), b + 5);
}

int idm_sweep_measured_speed(const idm_sweep_plan *plan, const char *out_dir, int threads, double *ns, double *ratio,
                             double *cost_left)
{
    *ns = *ratio = NAN;
    double left = 0;
    const int n = plan->n_runs;
    double *a = malloc((size_t)(3 * n + 1) * sizeof *a), *b = a ? a + n : NULL, *same = a ? a + 2 * n : NULL;
    if (!a)
        return 0;
    int m = 0, m_same = 0;
    for (int i = 0; i < n; i++) {
        const idm_sweep_run *r = &plan->runs[i];
        char path[4200];
        snprintf(path, sizeof path, "%s/runs/%s/summary.json", out_dir, r->name);
        cJSON *j = idm__sweep_read_json(path);
        const cJSON *g = cJSON_GetObjectItemCaseSensitive(j, "grains");
        const cJSON *st = cJSON_GetObjectItemCaseSensitive(j, "steps");
        const cJSON *ps = cJSON_GetObjectItemCaseSensitive(j, "ns_per_particle_step");
        const cJSON *th = cJSON_GetObjectItemCaseSensitive(j, "threads");
        if (cJSON_IsNumber(g) && cJSON_IsNumber(st) && cJSON_IsNumber(ps) && ps->valuedouble > 0 &&
            isfinite(ps->valuedouble) && r->cost > 0) {
            const int ran_on = cJSON_IsNumber(th) && th->valuedouble >= 1 ? (int)th->valuedouble : 1;
            a[m] = threads > 0 ? ps->valuedouble * ran_on / threads : ps->valuedouble;
            b[m] = g->valuedouble * st->valuedouble / r->cost;
            if (threads > 0 && ran_on == threads)
                same[m_same++] = ps->valuedouble;
            m++;
        } else {
            left += r->cost;
        }
        cJSON_Delete(j);
    }
    if (cost_left)
        *cost_left = left;
    if (m > 0) {
        *ns = m_same >= 3 ? idm__median(same, m_same) : idm__median(a, m);
        *ratio = idm__median(b, m);
    }
    free(a);
    return m;
}

/* steps particle-steps, taking the time of `weighted` frictionless ones */
static void print_hours(FILE *out, const char *what, double steps, double weighted, double ns)
{
    double s = weighted * ns * 1e-9;
    fprintf(out, "  %-22s %10.3g particle-steps  %8.3f h  (%.0f s)\n", what, steps, s / 3600.0, s);
}

/* How the runs to do (todo[k]) spread over N ranks, dealt as an MPI sweep
 * deals them: a few dear runs bound the wall time however many ranks
 * there are. */
static void print_spread(const idm_sweep_plan *plan, const bool *todo, double pending, FILE *out)
{
    const int n = plan->n_runs;
    double *cost = malloc((size_t)(n > 0 ? n : 1) * sizeof *cost);
    int *owner = malloc((size_t)(n > 0 ? n : 1) * sizeof *owner);
    if (cost && owner && pending > 0) {
        for (int i = 0; i < n; i++)
            cost[i] = plan->runs[i].cost;
        fprintf(out, "  the runs to do over N ranks (dealt as an MPI sweep deals them): the busiest holds");
        double most;
        for (int ranks = 2; ranks <= 16 && idm__sweep_deal(cost, todo, n, ranks, owner, &most); ranks *= 2)
            fprintf(out, "%s %.3g %% at N = %d", ranks == 2 ? "" : ",", 100.0 * most / pending, ranks);
        fprintf(out, " (1/N when even)\n");
    }
    free(cost);
    free(owner);
}

int idm_sweep_plan_print(const idm_sweep_plan *plan, const char *out_dir, double ns, FILE *out)
{
    int refused_named = 0;
    if (!(ns > 0))
        ns = IDM_SWEEP_NS_PER_STEP;
    const idm_params *p = &plan->params;
    fprintf(out, "plan %s: %d runs in %d series, %d beds", plan->path, plan->n_runs, plan->n_series, plan->n_beds);
    if (plan->n_duplicates)
        fprintf(out, " (%d duplicate runs listed once)", plan->n_duplicates);
    fprintf(out, "\n  mass model %s, dt %g s, impact.max_time %g s, stop_hold %g s\n", idm_mass_model_name(p->mass.model),
            p->integration.dt, p->impact.max_time, p->impact.stop_hold);
    fprintf(out, "  bed rules: width = max(%g d, %g m), height = max(delta_est + %g d, %g d), %d height tier%s%s\n",
            plan->rules.width_factor, plan->rules.min_width, plan->rules.margin_factor, plan->rules.min_height_factor,
            plan->rules.height_tiers, plan->rules.height_tiers == 1 ? "" : "s",
            plan->rules.frictionless_beds ? ", beds prepared without friction" : "");
    fprintf(out, "\nbeds (%s/beds/bed-<tag>.h5):\n  %-28s %9s %9s %8s %5s %10s %11s %s\n", out_dir ? out_dir : "DIR",
            "tag", "width/mm", "height/mm", "grains", "runs", "deepest/mm", "prep steps", out_dir ? "state" : "");
    for (int k = 0; k < plan->n_beds; k++) {
        const idm_sweep_bed *b = &plan->beds[k];
        char name[80];
        snprintf(name, sizeof name, "bed-%s", b->tag);
        char state[5600] = "", file[4200];
        idm__sweep_bed_path(plan, k, out_dir ? out_dir : "DIR", file, sizeof file);
        struct stat sb;
        if (b->file || (out_dir && stat(file, &sb) == 0)) { /* the run's own check (idm__sweep_bed_refused) */
            idm_bed bed;
            char why[1200];
            if (idm_bed_load(&bed, file) != IDM_OK) {
                snprintf(why, sizeof why, "%s", idm_last_error());
            } else {
                idm__sweep_bed_refused(plan, k, &bed, why, sizeof why);
                idm_bed_free(&bed);
            }
            refused_named += b->file && why[0];
            snprintf(state, sizeof state, "%s%s%s%s", b->file ? "named " : "exists", b->file ? file : "",
                     why[0] ? ", REFUSED: " : ", ok", why);
        } else if (out_dir) {
            snprintf(state, sizeof state, "%s", file_exists(out_dir, "beds", name, IDM_SWEEP_BED_CHECKPOINT_SUFFIX)
                                                    ? "to resume" : "to prepare");
        }
        fprintf(out, "  %-28s %9.4g %9.4g %8d %5d %10.4g %11.3g %s\n", b->tag, 1e3 * b->width, 1e3 * b->height,
                b->grains, b->n_runs, 1e3 * b->deepest, b->cost / fmax(1, b->grains), state);
    }
    fprintf(out, "\nruns (%s/runs/<name>/):\n  %-36s %-22s %10s %8s %9s %11s %s\n", out_dir ? out_dir : "DIR", "name",
            "bed", "delta_est", "v_i/V", "sim time", "part.-steps", out_dir ? "state" : "");
    double pending = 0, pending_w = 0;
    int n_pending = 0;
    bool *todo = malloc((size_t)(plan->n_runs > 0 ? plan->n_runs : 1) * sizeof *todo);
    for (int i = 0; i < plan->n_runs; i++) {
        const idm_sweep_run *r = &plan->runs[i];
        const char *state = "";
        if (out_dir) { /* as the sweep will see it (run/run_folder.h) */
            char dir[4200];
            snprintf(dir, sizeof dir, "%s/runs/%s", out_dir, r->name);
            switch (idm__run_folder_state(dir, NULL, 0)) {
            case IDM__RUN_FINISHED: state = "done"; break;
            case IDM__RUN_DAMAGED: state = "to rerun (summary damaged)"; break;
            case IDM__RUN_FAILED: state = "failed"; break;
            case IDM__RUN_INTERRUPTED: state = "to resume"; break;
            default: state = "to run"; break;
            }
        }
        const bool to_do = !out_dir || (strcmp(state, "done") != 0 && strcmp(state, "failed") != 0);
        if (todo)
            todo[i] = to_do;
        if (to_do) {
            pending += r->cost;
            pending_w += r->cost * idm_sweep_run_weight(plan, i);
            n_pending++;
        }
        char ran_on[64] = "", note[96] = "";
        if (strcmp(state, "done") == 0 && !plan->beds[r->bed].file) {
            done_on_bed(out_dir, r->name, ran_on, sizeof ran_on);
            if (ran_on[0] && strcmp(ran_on, plan->beds[r->bed].tag) != 0)
                snprintf(note, sizeof note, " (ran on %s)", ran_on);
        }
        double V = sqrt(r->rho_ratio * p->integration.gravity * r->d);
        fprintf(out, "  %-36s %-22s %7.4g mm %8.3g %7.4g s %11.3g %s%s\n", r->name, plan->beds[r->bed].tag,
                1e3 * r->delta_estimate, V > 0 ? r->vi / V : NAN, r->sim_time, r->cost, state, note);
    }
    double rs, bs, rw, bw;
    idm_sweep_plan_cost(plan, &rs, &bs);
    idm_sweep_plan_cost_weighted(plan, &rw, &bw);
    fprintf(out, "\nestimated cost at %g ns per particle-step (the whole machine; 12 ns = 2 threads on the "
                 "project's 2-core machine)", ns);
    if (rw + bw > rs + bs)
        fprintf(out, ", a frictional one %g times that", idm_sweep_friction_cost(2));
    fprintf(out, ":\n");
    print_hours(out, "runs", rs, rw, ns);
    print_hours(out, "beds (rough)", bs, bw, ns);
    print_hours(out, "total", rs + bs, rw + bw, ns);
    if (out_dir)
        print_hours(out, n_pending == plan->n_runs ? "runs to do (all)" : "runs still to do", pending, pending_w, ns);
    if (todo)
        print_spread(plan, todo, pending, out);
    free(todo);
    double worst = 0, worst_w = 0;
    for (int i = 0; i < plan->n_runs; i++) {
        const double c = (double)plan->beds[plan->runs[i].bed].grains * ceil(p->impact.max_time / p->integration.dt);
        worst += c;
        worst_w += c * idm_sweep_run_weight(plan, i);
    }
    print_hours(out, "runs, worst case", worst, worst_w, ns);
    fprintf(out, "  (a run's steps: max(2.5 tau_z, t_s of eq. (4.2) + impact.stop_hold), at most impact.max_time, "
                 "over dt; grains: the bed's;\n   worst case: every run goes on to impact.max_time without meeting "
                 "the stop rule)\n");
    double m_ns, m_ratio;
    const int m = out_dir ? idm_sweep_measured_speed(plan, out_dir, 0, &m_ns, &m_ratio, NULL) : 0;
    if (m > 0) {
        const double h = pending * m_ratio * m_ns * 1e-9 / 3600.0;
        fprintf(out, "measured on the %d run%s done in %s: a run's particle-step took %.3g ns (median, with the "
                     "other workers running) and a run %.3g times its estimated particle-steps, so the runs still "
                     "to do take %.3g h of one worker, %.3g h on 2, %.3g h on 4 (beds not included)\n",
                m, m == 1 ? "" : "s", out_dir, m_ns, m_ratio, h, h / 2, h / 4);
    }
    return refused_named;
}
