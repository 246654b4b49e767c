/* Internal: what sweep.c and sweep_plan.c share. */
#ifndef IMPACTDEM_SRC_SWEEP_INTERNAL_H
#define IMPACTDEM_SRC_SWEEP_INTERNAL_H

#include <cJSON.h>

/* The whole file as a malloc'd string (NULL if it cannot be read). */
char *idm__sweep_read_text(const char *path);
/* The file parsed as JSON (NULL if unreadable or not JSON). */
cJSON *idm__sweep_read_json(const char *path);

#endif
