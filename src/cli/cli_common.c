/* Shared command-line handling: parameters from --config and --set, number
 * parsing that names the option, and uniform error reports. */
#include "cli.h"

#include <errno.h>
#include <math.h>
#include <stdlib.h>
#include <unistd.h>

#include "impactdem/status.h"

bool cli_parse_double(const char *option, const char *arg, double *out)
{
    char *end;
    errno = 0;
    double v = strtod(arg, &end);
    if (end == arg || *end != '\0' || errno == ERANGE || !isfinite(v)) {
        fprintf(stderr, "impactdem: error: %s '%s' is not a finite number\n", option, arg);
        return false;
    }
    *out = v;
    return true;
}

bool cli_parse_positive(const char *cmd, const char *option, const char *arg, const char *unit, double *out)
{
    if (!cli_parse_double(option, arg, out))
        return false;
    if (*out > 0)
        return true;
    fprintf(stderr, "impactdem %s: error: %s must be > 0%s%s%s\n", cmd, option, unit ? " (" : "", unit ? unit : "",
            unit ? ")" : "");
    return false;
}

bool cli_parse_int(const char *option, const char *arg, long *out)
{
    char *end;
    errno = 0;
    long v = strtol(arg, &end, 10);
    if (end == arg || *end != '\0' || errno == ERANGE) {
        fprintf(stderr, "impactdem: error: %s '%s' is not an integer\n", option, arg);
        return false;
    }
    *out = v;
    return true;
}

int cli_common_option(cli_common *c, int opt, const char *arg)
{
    switch (opt) {
    case OPT_CONFIG: c->config = arg; return 1;
    case OPT_SET:
        if (c->nsets >= IDM_MAX_SETS) {
            fprintf(stderr, "impactdem: error: more than %d --set options\n", IDM_MAX_SETS);
            return -1;
        }
        c->sets[c->nsets++] = arg;
        return 1;
    case OPT_JSON: c->json = true; return 1;
    case OPT_QUIET: c->quiet = true; return 1;
    case OPT_THREADS: {
        long t;
        if (!cli_parse_int("--threads", arg, &t))
            return -1;
        if (t < 1 || t > 1024) {
            fprintf(stderr, "impactdem: error: --threads %ld: must be between 1 and 1024\n", t);
            return -1;
        }
        c->threads = (int)t;
        return 1;
    }
    case OPT_HELP: return 2;
    default: return 0;
    }
}

int cli_load_params(const cli_common *c, idm_params *p)
{
    idm_params_default(p);
    idm_status st = IDM_OK;
    if (c->config)
        st = idm_params_load_ini(p, c->config);
    for (int i = 0; st == IDM_OK && i < c->nsets; i++)
        st = idm_params_set(p, c->sets[i]);
    if (st == IDM_OK && c->threads > 0)
        p->integration.threads = c->threads;
    if (st == IDM_OK)
        st = idm_params_validate(p);
    if (st != IDM_OK) {
        fprintf(stderr, "impactdem: error: %s\n", idm_last_error());
        return idm_status_exit_code(st);
    }
    return 0;
}

int cli_report(const char *command, int status)
{
    fprintf(stderr, "impactdem %s: error: %s\n", command, idm_last_error());
    return idm_status_exit_code((idm_status)status);
}

bool cli_is_tty(void)
{
    return isatty(STDERR_FILENO) != 0;
}
