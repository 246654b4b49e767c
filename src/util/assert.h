/* Internal: IDM_ASSERT, the check of a programmer's error (an invariant the
 * code itself keeps, never bad input: input errors are idm_status codes
 * with a message, core/fail.h). Checked in debug builds (NDEBUG not
 * defined: the Debug and sanitizer builds CI runs), compiled out of
 * Release ones, so it may sit anywhere but a per-pair loop. A failed check
 * names the condition, file and line on stderr and aborts. */
#ifndef IMPACTDEM_SRC_UTIL_ASSERT_H
#define IMPACTDEM_SRC_UTIL_ASSERT_H

#include <stdio.h>
#include <stdlib.h>

#ifdef NDEBUG
#define IDM_ASSERT(cond) ((void)0)
#else
#define IDM_ASSERT(cond) ((cond) ? (void)0 : idm__assert_failed(#cond, __FILE__, __LINE__))
#endif

static inline void idm__assert_failed(const char *cond, const char *file, int line)
{
    fprintf(stderr, "impactdem: internal error: %s:%d: IDM_ASSERT(%s) failed\n", file, line, cond);
    abort();
}

#endif
