/* The bed jackknife (analysis_parts.h, docs/analysis.md): each bed's runs
 * left out in turn, since the runs of one bed share the packing under the
 * impact point. */
#include "analysis/analysis_parts.h"

#include <math.h>
#include <stdarg.h>
#include <stdlib.h>
#include <string.h>

#include "analysis/analysis_internal.h"
#include "analysis/force_points.h"
#include "core/fail.h"
#include "impactdem/fit.h"
#include "impactdem/model.h"
#include "util/median.h"

/* Runs thrown on one bed at one x0 share the packing under the impact
 * point. Without a bed name each run is its own packing. */
static bool idm__same_packing(const idm_run *a, const idm_run *b)
{
    if (a == b)
        return true;
    if (!a->bed[0] || !b->bed[0] || strcmp(a->bed, b->bed) != 0)
        return false;
    return isnan(a->x0) ? isnan(b->x0) : idm__same_value(a->x0, b->x0);
}

/* The estimates the jackknife gives a second standard error. */
static idm_estimate *idm__jackknifed(idm_analysis *a, int k)
{
    idm_estimate *e[] = {&a->alpha,      &a->beta,          &a->A,           &a->alpha_joint,
                         &a->beta_joint, &a->size_A,        &a->size_alpha,  &a->size_beta,
                         &a->size_kappa, &a->a_z,           &a->a_v,         &a->d1_over_d,
                         &a->ts_plateau, &a->t99_plateau,   &a->first_stop_plateau,
                         &a->a_z_depth,  &a->a_v_depth,     &a->ts_start.onset, &a->t99_start.onset};
    return k < (int)(sizeof e / sizeof e[0]) ? e[k] : NULL;
}

/* Every estimate of eq. (2.1), figs. 4-7 made again from the runs outside
 * packing c: the same functions on the subset (the force points of the
 * left-out runs dropped, not recomputed). */
static idm_status idm__estimates_without(const idm_run_set *set, const idm_analysis *a, const int *packing, int c,
                                         idm_analysis *t)
{
    const int N = set->n;
    memset(t, 0, sizeof *t);
    t->options = a->options;
    idm_run_set sub = {0};
    sub.runs = malloc((size_t)(N ? N : 1) * sizeof *sub.runs);
    const size_t nd = (size_t)(N ? N : 1);
    t->delta_over_d = malloc(nd * sizeof(double));
    t->H_over_d = malloc(nd * sizeof(double));
    t->compensated = malloc(nd * sizeof(double));
    t->v_i_over_V = malloc(nd * sizeof(double));
    t->t_s_over_tau_z = malloc(nd * sizeof(double));
    t->groups = malloc((size_t)(a->n_groups ? a->n_groups : 1) * sizeof *t->groups);
    t->points = malloc((size_t)(a->n_points ? a->n_points : 1) * sizeof *t->points);
    double *scratch = malloc(nd * 3 * sizeof(double));
    bool *left_out = malloc(nd * sizeof *left_out);
    idm_status st = IDM_OK;
    if (!sub.runs || !t->delta_over_d || !t->H_over_d || !t->compensated || !t->v_i_over_V || !t->t_s_over_tau_z ||
        !t->groups || !t->points || !scratch || !left_out) {
        st = idm_fail(IDM_ERR_MEMORY, "analyze: no memory for the jackknife");
        goto done;
    }
    for (int i = 0; i < N; i++)
        if (packing[i] != c)
            sub.runs[sub.n++] = set->runs[i]; /* shallow: the strings stay the set's */
    t->runs = sub.n;
    idm__scaling(&sub, t, scratch, scratch + nd, scratch + 2 * nd);
    /* started from the whole set's fit, which the subset's is near */
    const bool warm = a->a_z_depth.ok && a->a_v_depth.ok;
    if ((st = idm__size_fit(&sub, t)) != IDM_OK ||
        (st = idm__depth_fit(&sub, t, warm ? a->a_z_depth.value : IDM_MODEL_A_Z_PAPER,
                             warm ? a->a_v_depth.value : IDM_MODEL_A_V_PAPER)) != IDM_OK)
        goto done;
    /* the force fits run over the whole set's groups, with the points of the runs kept */
    memcpy(t->groups, a->groups, (size_t)a->n_groups * sizeof *t->groups);
    t->n_groups = a->n_groups;
    t->group_of_run = a->group_of_run;
    for (int j = 0; j < a->n_points; j++)
        if (packing[a->points[j].run] != c)
            t->points[t->n_points++] = a->points[j];
    st = idm__force_fits(set, t);
    t->group_of_run = NULL;
    if (st != IDM_OK)
        goto done;
    for (int i = 0; i < N; i++)
        left_out[i] = packing[i] == c;
    idm__stop_plateau(a, N, a->t_99_over_tau_z, "a t_99", left_out, scratch, &t->t99_plateau);
    idm__stop_plateau(a, N, a->t_first_over_tau_z, "a first stop", left_out, scratch, &t->first_stop_plateau);
    idm__plateau_start(a, N, a->t_99_over_tau_z, left_out, scratch, &t->t99_start);
done:
    free(left_out);
    free(sub.runs);
    free(scratch);
    return st;
}

static void idm__estimates_free(idm_analysis *t)
{
    free(t->delta_over_d);
    free(t->H_over_d);
    free(t->compensated);
    free(t->v_i_over_V);
    free(t->t_s_over_tau_z);
    free(t->groups);
    free(t->points);
    free(t->fits);
    memset(t, 0, sizeof *t);
}

/* se_J^2 = (B - 1)/B sum_b (theta_b - mean theta_b)^2 over the B packings
 * whose removal changes the estimate (its value, its n or whether it is
 * determined): a packing none of whose runs enters it is not a sample of it. */
idm_status idm__jackknife(const idm_run_set *set, idm_analysis *a)
{
    const int N = set->n;
    int *packing = malloc((size_t)(N ? N : 1) * sizeof *packing);
    if (!packing)
        return idm_fail(IDM_ERR_MEMORY, "analyze: no memory for the jackknife");
    int B = 0;
    for (int i = 0; i < N; i++) {
        packing[i] = -1;
        for (int j = 0; j < i && packing[i] < 0; j++)
            if (idm__same_packing(&set->runs[i], &set->runs[j]))
                packing[i] = packing[j];
        if (packing[i] < 0)
            packing[i] = B++;
    }
    int K = 0;
    while (idm__jackknifed(a, K))
        K++;
    double *theta = malloc((size_t)(B ? B : 1) * (size_t)K * sizeof *theta);
    signed char *state = malloc((size_t)(B ? B : 1) * (size_t)K); /* 0 unchanged, 1 changed, -1 undetermined */
    idm_status st = IDM_OK;
    if (!theta || !state) {
        st = idm_fail(IDM_ERR_MEMORY, "analyze: no memory for the jackknife");
        goto done;
    }
    for (int c = 0; c < B && st == IDM_OK; c++) {
        idm_analysis t;
        st = idm__estimates_without(set, a, packing, c, &t);
        for (int k = 0; k < K && st == IDM_OK; k++) {
            const idm_estimate *full = idm__jackknifed(a, k), *part = idm__jackknifed(&t, k);
            theta[c * K + k] = part->value;
            state[c * K + k] = !part->ok ? -1
                               : (part->n != full->n || memcmp(&part->value, &full->value, sizeof(double)) != 0) ? 1
                                                                                                                   : 0;
        }
        idm__estimates_free(&t);
    }
    for (int k = 0; k < K && st == IDM_OK; k++) {
        idm_estimate *e = idm__jackknifed(a, k);
        if (!e->ok)
            continue;
        int used = 0, lost = 0;
        double mean = 0;
        for (int c = 0; c < B; c++) {
            used += state[c * K + k] != 0;
            lost += state[c * K + k] < 0;
            if (state[c * K + k] > 0)
                mean += theta[c * K + k];
        }
        e->jackknife_beds = used;
        if (lost > 0) {
            snprintf(e->jackknife_reason, sizeof e->jackknife_reason,
                     "leaving out %d of the %d beds it uses leaves it undetermined", lost, used);
            continue;
        }
        if (used < 3) {
            snprintf(e->jackknife_reason, sizeof e->jackknife_reason, "needs >= 3 beds; its runs are on %d", used);
            continue;
        }
        mean /= used;
        double ss = 0;
        for (int c = 0; c < B; c++)
            if (state[c * K + k] > 0)
                ss += (theta[c * K + k] - mean) * (theta[c * K + k] - mean);
        e->se_jackknife = sqrt((used - 1.0) / used * ss);
        e->jackknife_reason[0] = '\0';
    }
done:
    free(packing);
    free(theta);
    free(state);
    return st;
}
