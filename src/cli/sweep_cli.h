/* Internal to the command-line program: what `sweep` and `reproduce` share. */
#ifndef IMPACTDEM_CLI_SWEEP_CLI_H
#define IMPACTDEM_CLI_SWEEP_CLI_H

#include <stdbool.h>

#include "impactdem/sweep.h"

/* Threads per run when --threads is not given: the plan's
 * integration.threads if set, else the cores shared between the local
 * workers and the MPI ranks on this machine (at least 1). */
int cli_sweep_default_threads(const idm_sweep_plan *plan, int workers);

/* idm_sweep_execute with the program's local workers (forked,
 * sweep_workers.c) and SIGINT/SIGTERM caught for it: a signal stops the
 * sweep with its runs checkpointed (IDM_ERR_INTERRUPTED). */
idm_status cli_sweep_execute(const idm_sweep_plan *plan, const idm_sweep_options *o, idm_sweep_report *report);

/* Load the plan (errors printed, exit code returned) and execute it; 0 when
 * every run is done, 1 if some failed, were interrupted or on error. */
int cli_sweep_plan_execute(const char *command, const char *plan_path, const idm_sweep_options *o,
                           idm_sweep_report *report);

#endif
