/* Internal: a monotonic wall clock for the phase timers. */
#ifndef IMPACTDEM_SRC_CLOCK_H
#define IMPACTDEM_SRC_CLOCK_H

#include <time.h>

static inline double idm_clock_seconds(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

#endif
