/* Status codes: their names (the messages are fail.c's). */
#include "impactdem/status.h"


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
