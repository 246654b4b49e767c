/* SIGINT and SIGTERM, the program's alone (cli.h): the library installs
 * no handler; a command that can stop cleanly catches them here and hands
 * the library cli_stop_requested, which the impact, the bed preparation
 * and the sweep ask between blocks of work (each then saves a checkpoint
 * and returns IDM_ERR_INTERRUPTED). */
#include <signal.h>
#include <stdbool.h>
#include <string.h>

#include "cli.h"

static volatile sig_atomic_t caught = 0;
static struct sigaction old_int, old_term;
static int depth = 0; /* nested catch/release pairs restore once */

static void on_signal(int sig)
{
    caught = sig;
}

void cli_signals_catch(void)
{
    if (depth++ > 0)
        return;
    struct sigaction sa;
    memset(&sa, 0, sizeof sa);
    sa.sa_handler = on_signal;
    sigemptyset(&sa.sa_mask);
    caught = 0;
    sigaction(SIGINT, &sa, &old_int);
    sigaction(SIGTERM, &sa, &old_term);
}

void cli_signals_release(void)
{
    if (depth == 0 || --depth > 0)
        return;
    sigaction(SIGINT, &old_int, NULL);
    sigaction(SIGTERM, &old_term, NULL);
}

int cli_signal_caught(void)
{
    return caught;
}

bool cli_stop_requested(void *unused)
{
    (void)unused;
    return caught != 0;
}
