/* Internal to the command-line program: MPI behind a small wrapper, so the
 * library has no MPI and a serial build (IDM_WITH_MPI=OFF or no MPI found)
 * has none at all. MPI is initialised only when the process was started by
 * an MPI launcher (its environment has OMPI_COMM_WORLD_SIZE, PMI_SIZE or
 * PMIX_RANK), so a plain `impactdem sweep` needs no MPI runtime. */
#ifndef IMPACTDEM_CLI_MPI_WRAP_H
#define IMPACTDEM_CLI_MPI_WRAP_H

#include <stdbool.h>

#include "impactdem/sweep.h"

/* Start MPI if launched by mpirun and fill `comm` (rank 0 of 1 otherwise).
 * Returns 0, or an exit code with the message printed (launched as several
 * ranks by a build without MPI). */
int cli_mpi_init(int *argc, char ***argv, idm_sweep_comm *comm);

/* True once cli_mpi_init started MPI. */
bool cli_mpi_active(void);

/* Processes of this job on this machine (OMPI_COMM_WORLD_LOCAL_SIZE; 1 when
 * not under mpirun), to share the cores between ranks. */
int cli_mpi_local_size(void);

/* Wait for every rank (no-op without MPI). */
void cli_mpi_barrier(void);

/* End MPI (no-op if it was not started). */
void cli_mpi_finalize(void);

#endif
