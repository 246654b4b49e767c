/* impactdem: status codes and error messages.
 *
 * Runtime errors (bad input, files, memory, a simulation that blew up) are
 * returned as idm_status codes; the function that detected the error also
 * records a human-readable message (what and where) retrievable with
 * idm_last_error(). Programmer errors (a broken invariant, never bad
 * input) are checked by IDM_ASSERT inside the library, in debug builds.
 *
 * Naming scheme of the whole library: idm_noun_verb() public, idm__name()
 * internal, IDM_ macros, idm_type structs.
 */
#ifndef IMPACTDEM_STATUS_H
#define IMPACTDEM_STATUS_H

typedef enum idm_status {
    IDM_OK = 0,
    IDM_ERR_CONFIG = 1,   /* bad configuration value, key or file            */
    IDM_ERR_IO = 2,       /* file could not be read or written               */
    IDM_ERR_FORMAT = 3,   /* file is corrupt, truncated or of another format */
    IDM_ERR_MEMORY = 4,   /* allocation failed                               */
    IDM_ERR_UNSTABLE = 5, /* NaN, runaway overlap: the time step is too large */
    IDM_ERR_ESCAPED = 6,  /* a body left the box                             */
    IDM_ERR_ARGUMENT = 7, /* bad command-line argument                       */
    IDM_ERR_INTERRUPTED = 8 /* stopped on request (a stop callback) after a clean checkpoint */
} idm_status;

/* Short name of a status code ("configuration error", ...). */
const char *idm_status_name(idm_status status);

/* The message recorded by the most recent failing call on this thread. */
const char *idm_last_error(void);

#endif
