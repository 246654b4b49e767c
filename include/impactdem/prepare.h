/* impactdem: bed preparation by sedimentation.
 *
 * Protocol (every stage is recorded in the bed's provenance):
 *  A. rain: grains of diameter uniform in [diameter_min, diameter_max] d_g
 *     are placed without overlap in random rows at packing fraction
 *     bed.fill_fraction, at rest but for tiny random velocities;
 *  B. sedimentation, accelerated where it cannot change the result: the
 *     stiffness is multiplied by bed.prep_stiffness_factor (overlaps stay
 *     below 1e-3 d_g under the bed's weight), the time step is bed.prep_dt
 *     (the soft contact lasts longer), and a viscous drag bed.prep_drag
 *     removes kinetic energy, until the grains have fallen and nearly stopped;
 *  C. hardening: the true stiffness and time step, drag still on, until the
 *     kinetic energy per grain is below a tenth of bed.rest_kinetic;
 *  D. relaxation under the true model (no drag, true k and dt) until the
 *     bed is at rest: kinetic energy per grain < bed.rest_kinetic and largest
 *     grain speed < bed.rest_speed, checked every 1000 steps, after at least
 *     2000 steps.
 */
#ifndef IMPACTDEM_PREPARE_H
#define IMPACTDEM_PREPARE_H

#include "impactdem/bed.h"
#include "impactdem/params.h"

typedef struct idm_prepare_progress {
    const char *stage;      /* "sediment", "harden", "relax"            */
    double sim_time;        /* simulated time in this preparation (s)   */
    uint64_t steps;
    double kinetic_per_grain; /* J                                      */
    double max_speed;       /* m/s                                      */
    double wall_seconds;
} idm_prepare_progress;

/* Returns true to go on; false stops the preparation (a signal, say):
 * idm_bed_prepare then returns IDM_ERR_INTERRUPTED and gives no bed. */
typedef bool (*idm_prepare_callback)(void *user, const idm_prepare_progress *progress);

/* Number of grains that fill width x height at packing fraction phi:
 * INT_MAX where that is more, 0 where it is not a number. */
int idm_prepare_grains_for_height(const idm_params *p, double width, double height, double phi);

/* Prepare a bed of `grains` grains in a box of the given width (m). The
 * callback (may be NULL) is called every few thousand steps. */
idm_status idm_bed_prepare(const idm_params *p, double width, int grains, idm_bed *out,
                           idm_prepare_callback callback, void *user);

/* The same, resumable. With `checkpoint` a path (NULL: as above), the
 * preparation saves its state there every impact.checkpoint_minutes of
 * wall time and when the callback stops it, and when the file exists it
 * goes on from it rather than from the rain; the bed is bitwise the one an
 * uninterrupted preparation makes. A checkpoint of another preparation
 * (other parameters, width or grain count) is refused, naming the first
 * difference. The file is left in place: remove it once the bed is saved. */
idm_status idm_bed_prepare_resumable(const idm_params *p, double width, int grains, const char *checkpoint,
                                     idm_bed *out, idm_prepare_callback callback, void *user);

#endif
