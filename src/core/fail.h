/* Internal: how the library reports a runtime error. The function that
 * finds it records what and where with idm_fail, returning the status, and
 * the caller reads the message with idm_last_error() (status.h): libuv's
 * uv_strerror model, with the message made where the facts are known.
 * Not part of the public API: a program reports its own errors itself. */
#ifndef IMPACTDEM_SRC_CORE_FAIL_H
#define IMPACTDEM_SRC_CORE_FAIL_H

#include <stdarg.h>

#include "impactdem/status.h"

/* Record a message for idm_last_error() and return `status` (printf-style). */
idm_status idm_fail(idm_status status, const char *fmt, ...) __attribute__((format(printf, 2, 3)));

#endif
