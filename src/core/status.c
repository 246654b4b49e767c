/* Status codes and the per-thread last-error message. */
#include "impactdem/status.h"

#include <stdarg.h>
#include <stdio.h>

#include "core/fail.h"

static _Thread_local char last_message[1024];

const char *idm_status_name(idm_status status)
{
    switch (status) {
    case IDM_OK: return "ok";
    case IDM_ERR_CONFIG: return "configuration error";
    case IDM_ERR_IO: return "input/output error";
    case IDM_ERR_FORMAT: return "file format error";
    case IDM_ERR_MEMORY: return "out of memory";
    case IDM_ERR_UNSTABLE: return "numerical instability";
    case IDM_ERR_ESCAPED: return "body left the box";
    case IDM_ERR_ARGUMENT: return "bad argument";
    case IDM_ERR_INTERRUPTED: return "interrupted";
    }
    return "unknown status";
}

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

int idm_status_exit_code(idm_status status)
{
    switch (status) {
    case IDM_OK: return 0;
    case IDM_ERR_CONFIG:
    case IDM_ERR_FORMAT:
    case IDM_ERR_ARGUMENT: return 2;
    default: return 1;
    }
}
