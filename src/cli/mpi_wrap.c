/* MPI for the sweep, behind mpi_wrap.h; the serial fallback when the program
 * is built without MPI. */
#include "mpi_wrap.h"

#include "cli.h"

#include <stdio.h>
#include <stdlib.h>

#ifdef IDM_HAVE_MPI
#include <mpi.h>
#endif

static bool mpi_started = false;

static long env_long(const char *name)
{
    const char *v = getenv(name);
    if (!v || !*v)
        return -1;
    char *end;
    long n = strtol(v, &end, 10);
    return *end == '\0' ? n : -1;
}

/* Launched by an MPI launcher? Then the size it announces (>= 1). */
static long launcher_size(void)
{
    long n = env_long("OMPI_COMM_WORLD_SIZE");
    if (n < 1)
        n = env_long("PMI_SIZE");
    if (n < 1 && getenv("PMIX_RANK"))
        n = 1;
    return n;
}

int cli_mpi_local_size(void)
{
    long n = env_long("OMPI_COMM_WORLD_LOCAL_SIZE");
    if (n < 1)
        n = env_long("MPI_LOCALNRANKS");
    return n >= 1 ? (int)n : 1;
}

bool cli_mpi_active(void)
{
    return mpi_started;
}

#ifdef IDM_HAVE_MPI
static idm_status mpi_barrier(void *user)
{
    (void)user;
    if (MPI_Barrier(MPI_COMM_WORLD) != MPI_SUCCESS)
        return idm_fail(IDM_ERR_IO, "MPI_Barrier failed");
    return IDM_OK;
}

static idm_status mpi_allreduce_max(void *user, int *values, int n)
{
    (void)user;
    if (MPI_Allreduce(MPI_IN_PLACE, values, n, MPI_INT, MPI_MAX, MPI_COMM_WORLD) != MPI_SUCCESS)
        return idm_fail(IDM_ERR_IO, "MPI_Allreduce failed");
    return IDM_OK;
}
#endif

int cli_mpi_init(int *argc, char ***argv, idm_sweep_comm *comm)
{
    comm->rank = 0;
    comm->size = 1;
    comm->user = NULL;
    comm->barrier = NULL;
    comm->allreduce_max = NULL;
    long announced = launcher_size();
    if (announced < 1)
        return 0;
#ifdef IDM_HAVE_MPI
    int provided;
    /* OpenMP threads compute; only the main thread calls MPI */
    if (MPI_Init_thread(argc, argv, MPI_THREAD_FUNNELED, &provided) != MPI_SUCCESS) {
        cli_error(NULL, "MPI_Init failed");
        return 1;
    }
    mpi_started = true;
    MPI_Comm_rank(MPI_COMM_WORLD, &comm->rank);
    MPI_Comm_size(MPI_COMM_WORLD, &comm->size);
    comm->barrier = mpi_barrier;
    comm->allreduce_max = mpi_allreduce_max;
    return 0;
#else
    (void)argc;
    (void)argv;
    if (announced > 1) {
        cli_error(NULL, "started as %ld MPI ranks, but this impactdem was built without MPI "
                        "(install libopenmpi-dev and rebuild, or run without mpirun and use --workers)", announced);
        return 2;
    }
    return 0;
#endif
}

void cli_mpi_barrier(void)
{
#ifdef IDM_HAVE_MPI
    if (mpi_started)
        MPI_Barrier(MPI_COMM_WORLD);
#endif
}

void cli_mpi_finalize(void)
{
#ifdef IDM_HAVE_MPI
    if (mpi_started) {
        MPI_Finalize();
        mpi_started = false;
    }
#endif
}
