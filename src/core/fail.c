/* The per-thread message of the last runtime error (fail.h, status.h). */
#include "core/fail.h"

#include <stdio.h>

static _Thread_local char last_message[1024];

const char *idm_last_error(void)
{
    return last_message;
}

idm_status idm_fail(idm_status status, const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(last_message, sizeof last_message, fmt, ap);
    va_end(ap);
    return status;
}
