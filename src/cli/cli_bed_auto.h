/* Internal to the program: `impact --bed auto`, a bed sized for the run by
 * the rules a sweep applies (idm_sweep_estimate_run), prepared once into a
 * cache folder and reused by every later run that needs the same bed. */
#ifndef IMPACTDEM_CLI_BED_AUTO_H
#define IMPACTDEM_CLI_BED_AUTO_H

#include <stdbool.h>
#include <stddef.h>

#include "impactdem/params.h"
#include "impactdem/sweep.h"

/* The cache folder: `option` (--bed-cache) if given, else
 * $IMPACTDEM_BED_CACHE, else $XDG_CACHE_HOME/impactdem/beds, else
 * $HOME/.cache/impactdem/beds. False if none can be named. */
bool cli_bed_cache_folder(const char *option, char *out, size_t size);

/* The bed for the run of p (impact.diameter, density_ratio, impact_speed
 * set): its estimate into *est, its file in `cache` into `path` (named by
 * its size, seed and a checksum of the parameters that make a bed), reused
 * when it exists and fits, else prepared there (resumable after a signal
 * from `path`.prep). Prints what it does to stderr unless quiet. Returns
 * the exit code: 0, or 2 with a message, or 1 when a signal stopped the
 * preparation (the next call goes on from its checkpoint). */
int cli_bed_auto(const char *cmd, const idm_params *p, const char *cache, int threads, bool quiet,
                 idm_run_estimate *est, char *path, size_t size);

#endif
