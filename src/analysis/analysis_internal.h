/* Internal to src/analysis: small helpers shared by the analysis files. */
#ifndef IMPACTDEM_ANALYSIS_INTERNAL_H
#define IMPACTDEM_ANALYSIS_INTERNAL_H

#include <stdbool.h>

/* malloc'd copy of s (NULL when out of memory). */
char *idm__strdup(const char *s);
/* malloc'd "a/b" (NULL when out of memory). */
char *idm__path_join(const char *a, const char *b);
/* Equal to a relative 1e-6 (the tolerance for grouping runs by d and rho/rho_g). */
bool idm__same_value(double a, double b);

#endif
