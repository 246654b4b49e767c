/* A sweep's local workers, the program's (sweep_cli.h): the library does
 * not fork (idm_sweep_workers in sweep.h). The parent forks n copies of
 * itself, each doing idm_sweep_work; it then waits for them, prints the
 * progress (idm_sweep_watch), records the run of a worker that died
 * (idm_sweep_worker_lost) and, at SIGINT or SIGTERM, asks every worker to
 * stop (SIGTERM: each checkpoints its run and exits with 3). */
#include <errno.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/types.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

#include "cli.h"
#include "sweep_cli.h"

static idm_status run_workers(void *ctx, idm_sweep_exec *exec, int n)
{
    (void)ctx;
    pid_t *pids = calloc((size_t)n, sizeof *pids);
    if (!pids) {
        idm_sweep_log(exec, "out of memory for the workers");
        return IDM_ERR_MEMORY;
    }
    int started = 0;
    for (int w = 0; w < n; w++) {
        pid_t pid = fork();
        if (pid < 0) {
            idm_sweep_log(exec, "cannot fork worker %d: %s", w, strerror(errno));
            break;
        }
        if (pid == 0)
            _exit(idm_sweep_work(exec));
        pids[started++] = pid;
    }
    if (started == 0) {
        free(pids);
        return IDM_ERR_IO;
    }
    int alive = started;
    bool forwarded = false, interrupted = false;
    while (alive > 0) {
        int status;
        pid_t pid = waitpid(-1, &status, WNOHANG);
        if (pid > 0) {
            for (int w = 0; w < started; w++)
                if (pids[w] == pid) {
                    pids[w] = 0;
                    alive--;
                }
            if (WIFEXITED(status) && WEXITSTATUS(status) == 3)
                interrupted = true;
            if (WIFSIGNALED(status) || (WIFEXITED(status) && WEXITSTATUS(status) != 0 && WEXITSTATUS(status) != 3)) {
                char how[64];
                snprintf(how, sizeof how, "%s %d", WIFSIGNALED(status) ? "signal" : "exit code",
                         WIFSIGNALED(status) ? WTERMSIG(status) : WEXITSTATUS(status));
                idm_sweep_worker_lost(exec, (long)pid, how);
                if (WIFSIGNALED(status) && (WTERMSIG(status) == SIGINT || WTERMSIG(status) == SIGTERM))
                    interrupted = true;
            }
            continue;
        }
        if (pid < 0 && errno != EINTR)
            break;
        if (cli_signal_caught() && !forwarded) {
            for (int w = 0; w < started; w++)
                if (pids[w] > 0)
                    kill(pids[w], SIGTERM);
            forwarded = true;
            interrupted = true;
        }
        idm_sweep_watch(exec);
        struct timespec ts = {0, 200 * 1000 * 1000};
        nanosleep(&ts, NULL);
    }
    free(pids);
    return interrupted ? IDM_ERR_INTERRUPTED : IDM_OK;
}

static const idm_sweep_workers workers = {run_workers, NULL};

idm_status cli_sweep_execute(const idm_sweep_plan *plan_in, const idm_sweep_options *o, idm_sweep_report *report)
{
    idm_sweep_plan plan = *plan_in; /* a shallow copy: the roots of every run are the environment's */
    (void)cli_roots(&plan.params.integration.roots); /* checked by main() */
    idm_sweep_options opt = *o;
    opt.spawn = &workers;
    opt.stop_requested = cli_stop_requested;
    cli_signals_catch();
    idm_status st = idm_sweep_execute(&plan, &opt, report);
    cli_signals_release();
    return st;
}
