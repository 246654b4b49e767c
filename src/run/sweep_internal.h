/* Internal: what the sweep's files (sweep_*.c) share. */
#ifndef IMPACTDEM_SRC_SWEEP_INTERNAL_H
#define IMPACTDEM_SRC_SWEEP_INTERNAL_H

#include <stdbool.h>
#include <stddef.h>

#include <cJSON.h>

#include "impactdem/bed.h"
#include "impactdem/sweep.h"

/* A bed being prepared keeps its checkpoint beside it, as
 * beds/bed-<tag>.prep-checkpoint.h5, until the bed file is written. */
#define IDM_SWEEP_BED_CHECKPOINT_SUFFIX ".prep-checkpoint.h5"

/* A run's simulated time: the stop of eq. (4.2) plus the stop rule's hold,
 * at least 2.5 tau_z, at most impact.max_time (sweep_estimate.c). */
double idm__sweep_sim_time(const idm_params *p, double d, double r_eff, double vi);

/* The steps a bed of this height takes to prepare: rough (sweep_estimate.c). */
double idm__sweep_bed_prep_steps(double height);

/* The one check of a bed file against the plan, made by the run (before
 * any run on bed b) and by the dry run and the plan's load (a named bed):
 * it must hold bed b's grains in its width, and its describing parameters
 * (idm_params_describe_bed: material, contact, mass, gravity, the [bed]
 * protocol keys and seed) must be the plan's, the geometry keys
 * (bed.width, height, grains) being the bed's own (`prepare` records its
 * --height as given, 0 with --grains). Returns true, with the reason in
 * `why`, if the bed cannot be used; else `why` is "". */
bool idm__sweep_bed_refused(const idm_sweep_plan *plan, int b, const idm_bed *bed, char *why, size_t size);

/* The friction bed b is prepared with, into p (the plan's parameters):
 * none with [bed] frictionless = true, else its runs' mu when their series
 * sets one; a named bed's own (p unchanged). */
void idm__sweep_bed_friction(const idm_sweep_plan *plan, int b, idm_params *p);

/* The file of bed b: the one the plan names, or DIR/beds/bed-<tag>.h5. */
void idm__sweep_bed_path(const idm_sweep_plan *plan, int b, const char *dir, char *out, size_t size);

/* How an MPI sweep deals items (beds, runs) to its ranks, the same on
 * every rank without talking: the items still to do (todo[k]), dearest
 * first (ties: the plan's order), each to the rank with the least
 * estimated cost so far (ties: the lowest rank), the longest-processing-
 * time rule (its busiest rank within 4/3 of the best possible, where
 * dealing k % N can leave one rank all the dear runs of a grid). owner[k]
 * = the rank, or -1 for items not to do; *busiest (if not NULL) the
 * largest cost a rank got. Returns false out of memory. */
bool idm__sweep_deal(const double *cost, const bool *todo, int n, int ranks, int *owner, double *busiest);

/* How far a run in progress is: the time t of the last whole row of its
 * series.csv (an impact's rows, t = 0 at the first contact) over the
 * simulated time the plan expects of it, in [0, cap]; 0 when there is no
 * such row yet. Read from the file's last 4 kB, so cheap at any length. */
double idm__sweep_run_progress(const char *series_path, double sim_time, double cap);

/* A run's ns per particle-step between two of its rows (simulated times
 * t0 < t, in seconds after contact, at wall-clock times wall0 < wall) on
 * grains grains at time step dt; 0 if less than a step or no time lies
 * between them. */
double idm__sweep_live_ns(double grains, double dt, double t0, double wall0, double t, double wall);

/* The ETA text of a progress line: "ETA 1h02m03s" for seconds, then the
 * note (without it, nothing); when past names a run going on beyond the
 * simulated time the plan expects of it (its part done is then capped and
 * the ETA only bounds what is left from below), "ETA at least ..." and
 * that run's name. */
void idm__sweep_eta_format(char *out, size_t size, double seconds, const char *note, const char *past);

/* The whole file as a malloc'd string (NULL if it cannot be read). */
char *idm__sweep_read_text(const char *path);
/* The file parsed as JSON (NULL if unreadable or not JSON). */
cJSON *idm__sweep_read_json(const char *path);

#endif
