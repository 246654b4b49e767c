/* Shared command-line handling: parameters from --config and --set, number
 * parsing that names the option, and uniform error reports. */
#include "cli.h"

#include <cJSON.h>
#include <errno.h>
#include <getopt.h>
#include <math.h>
#include <omp.h>
#include <stdarg.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "impactdem/status.h"

bool cli_parse_double(const char *option, const char *arg, double *out)
{
    char *end;
    errno = 0;
    double v = strtod(arg, &end);
    if (end == arg || *end != '\0' || errno == ERANGE || !isfinite(v)) {
        cli_error(NULL, "%s '%s' is not a finite number", option, arg);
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
    cli_error(cmd, "%s must be > 0%s%s%s", option, unit ? " (" : "", unit ? unit : "", unit ? ")" : "");
    return false;
}

bool cli_parse_int(const char *option, const char *arg, long *out)
{
    char *end;
    errno = 0;
    long v = strtol(arg, &end, 10);
    if (end == arg || *end != '\0' || errno == ERANGE) {
        cli_error(NULL, "%s '%s' is not an integer", option, arg);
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
            cli_error(NULL, "more than %d --set options", IDM_MAX_SETS);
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
            cli_error(NULL, "--threads %ld: must be between 1 and 1024", t);
            return -1;
        }
        c->threads = (int)t;
        return 1;
    }
    case OPT_HELP: return 2;
    default: return 0;
    }
}

int cli_cap_threads(int threads, const char *option)
{
    const int procs = omp_get_num_procs();
    const int asked = threads > 0 ? threads : omp_get_max_threads();
    if (procs < 1 || asked <= procs)
        return threads;
    fprintf(stderr, "impactdem: warning: %s %d is more than the %d processor%s this process may use: using %d\n",
            threads > 0 ? option : "OMP_NUM_THREADS", asked, procs, procs > 1 ? "s" : "", procs);
    return procs;
}

int cli_load_params(const cli_common *c, idm_params *p)
{
    idm_params base;
    idm_params_default(&base);
    return cli_load_params_from(c, &base, p);
}

int cli_load_params_from(const cli_common *c, const idm_params *base, idm_params *p)
{
    *p = *base;
    idm_status st = IDM_OK;
    if (c->config)
        st = idm_params_load_ini(p, c->config);
    for (int i = 0; st == IDM_OK && i < c->nsets; i++)
        st = idm_params_set(p, c->sets[i]);
    if (st == IDM_OK && c->threads > 0)
        p->integration.threads = c->threads;
    if (st == IDM_OK)
        p->integration.threads = cli_cap_threads(p->integration.threads, c->threads > 0 ? "--threads"
                                                                                      : "integration.threads");
    if (st == IDM_OK)
        st = idm_params_validate(p);
    if (st != IDM_OK) {
        cli_error(NULL, "%s", idm_last_error());
        return idm_status_exit_code(st);
    }
    return 0;
}

static struct {
    bool json;         /* --json was given                        */
    bool json_printed; /* the command printed its own JSON object */
    char first[1024];  /* the first error message                 */
} report;

int cli_error(const char *command, const char *fmt, ...)
{
    char msg[sizeof report.first];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(msg, sizeof msg, fmt, ap);
    va_end(ap);
    fprintf(stderr, "impactdem%s%s: error: %s\n", command ? " " : "", command ? command : "", msg);
    if (!report.first[0])
        snprintf(report.first, sizeof report.first, "%s", msg);
    return 2;
}

int cli_report(const char *command, int status)
{
    cli_error(command, "%s", idm_last_error());
    return idm_status_exit_code((idm_status)status);
}

bool cli_set_number(const char *command, idm_params *p, const char *section, const char *key, double v)
{
    char buf[64];
    snprintf(buf, sizeof buf, "%.15g", v); /* as typed, unless that loses a bit */
    if (strtod(buf, NULL) != v)
        snprintf(buf, sizeof buf, "%.17g", v);
    if (idm_params_set_value(p, section, key, buf, "command line") == IDM_OK)
        return true;
    cli_error(command, "%s", idm_last_error());
    return false;
}

int cli_report_input(const char *command, int status)
{
    cli_error(command, "%s", idm_last_error());
    return status == IDM_ERR_IO ? 2 : idm_status_exit_code((idm_status)status);
}

int cli_usage_error(const char *command, char **argv, const char *help)
{
    /* getopt_long leaves optind past the offending word */
    const char *word = optind > 0 ? argv[optind - 1] : "?";
    if (optopt && optopt < 256 && strncmp(word, "--", 2) != 0)
        cli_error(command, "unknown option or missing value: '-%c'", optopt);
    else
        cli_error(command, "unknown option or missing value: '%s'", word);
    fputs(help, stderr);
    return 2;
}

void cli_set_json(bool on)
{
    report.json = on;
}

void cli_print_json_text(const char *text)
{
    puts(text);
    report.json_printed = true;
}

void cli_print_json(cJSON *obj)
{
    char *text = obj ? cJSON_Print(obj) : NULL;
    if (text)
        cli_print_json_text(text);
    else
        cli_error(NULL, "no memory for the JSON output");
    free(text);
    cJSON_Delete(obj);
}

int cli_finish(int rc)
{
    if (rc != 0 && report.json && !report.json_printed) {
        cJSON *o = cJSON_CreateObject();
        cJSON_AddStringToObject(o, "error", report.first[0] ? report.first : "failed (see stderr)");
        cJSON_AddNumberToObject(o, "exit", rc);
        char *text = cJSON_PrintUnformatted(o);
        if (text)
            puts(text);
        free(text);
        cJSON_Delete(o);
    }
    fflush(stdout);
    return rc;
}

bool cli_is_tty(void)
{
    return isatty(STDERR_FILENO) != 0;
}
