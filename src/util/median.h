/* Internal: the ascending order of doubles (for qsort) and the median, one
 * copy for the library and the program. */
#ifndef IMPACTDEM_SRC_UTIL_MEDIAN_H
#define IMPACTDEM_SRC_UTIL_MEDIAN_H

#include <math.h>
#include <stdlib.h>

/* qsort's comparison, ascending (a NaN compares equal to everything). */
static inline int idm__cmp_double(const void *a, const void *b)
{
    const double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

/* The median of x[0..n-1], already sorted; NaN for none. */
static inline double idm__median_sorted(const double *x, int n)
{
    if (n <= 0)
        return NAN;
    return n % 2 ? x[n / 2] : 0.5 * (x[n / 2 - 1] + x[n / 2]);
}

/* The median of x[0..n-1], which it sorts in place; NaN for none. */
static inline double idm__median(double *x, int n)
{
    if (n <= 0)
        return NAN;
    qsort(x, (size_t)n, sizeof *x, idm__cmp_double);
    return idm__median_sorted(x, n);
}

#endif
