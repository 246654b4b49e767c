/* Internal: what sweep.c and sweep_plan.c share. */
#ifndef IMPACTDEM_SRC_SWEEP_INTERNAL_H
#define IMPACTDEM_SRC_SWEEP_INTERNAL_H

#include <cJSON.h>

/* A bed being prepared keeps its checkpoint beside it, as
 * beds/bed-<tag>.prep-checkpoint.h5, until the bed file is written. */
#define IDM_SWEEP_BED_CHECKPOINT_SUFFIX ".prep-checkpoint.h5"

/* The whole file as a malloc'd string (NULL if it cannot be read). */
char *idm__sweep_read_text(const char *path);
/* The file parsed as JSON (NULL if unreadable or not JSON). */
cJSON *idm__sweep_read_json(const char *path);

#endif
