/* Internal to src/analysis: small helpers shared by the analysis files
 * (analysis_internal.c). */
#ifndef IMPACTDEM_ANALYSIS_INTERNAL_H
#define IMPACTDEM_ANALYSIS_INTERNAL_H

#include <stdbool.h>

#include "impactdem/status.h"

struct cJSON;

/* malloc'd copy of s (NULL when out of memory). */
char *idm__strdup(const char *s);
/* malloc'd "a/b" (NULL when out of memory). */
char *idm__path_join(const char *a, const char *b);
/* Equal to a relative 1e-6 (the tolerance for grouping runs by d and rho/rho_g). */
bool idm__same_value(double a, double b);
/* DIR/NAME (at most 16 MB, through the input rule) parsed whole: *json is
 * NULL if it is not JSON; *path the malloc'd path (NULL on an error). */
idm_status idm__read_json(const char *dir, const char *name, char **path, struct cJSON **json);

#endif
