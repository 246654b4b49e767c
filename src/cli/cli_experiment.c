/* "This experiment" on the command line (cli_experiment.h). */
#include "cli_experiment.h"

#include <math.h>
#include <stddef.h>
#include <stdio.h>

#include "cli.h"

void cli_experiment_init(cli_experiment *e)
{
    e->d = e->rho_ratio = e->density = e->vi = e->drop_height = NAN;
}

int cli_experiment_option(cli_experiment *e, const char *cmd, int opt, const char *arg)
{
    static const struct {
        int opt;
        const char *name, *unit;
        size_t off;
    } table[] = {{OPT_EXP_D, "--d", "m", offsetof(cli_experiment, d)},
                 {OPT_EXP_RHO, "--rho-ratio", NULL, offsetof(cli_experiment, rho_ratio)},
                 {OPT_EXP_DENSITY, "--density", "kg/m^3", offsetof(cli_experiment, density)},
                 {OPT_EXP_VI, "--vi", "m/s", offsetof(cli_experiment, vi)},
                 {OPT_EXP_DROP, "--drop-height", "m", offsetof(cli_experiment, drop_height)}};
    for (size_t k = 0; k < sizeof table / sizeof table[0]; k++) {
        if (table[k].opt != opt)
            continue;
        double *v = (double *)((char *)e + table[k].off);
        if (!isnan(*v)) {
            cli_error(cmd, "%s given twice", table[k].name);
            return -1;
        }
        if (opt == OPT_EXP_VI || opt == OPT_EXP_DROP) { /* 0 is a drop from rest onto the surface */
            if (!cli_parse_double(table[k].name, arg, v))
                return -1;
            if (!(*v >= 0) || !isfinite(*v)) {
                cli_error(cmd, "%s %s must be >= 0 (%s)", table[k].name, arg,
                        table[k].unit);
                return -1;
            }
            return 1;
        }
        return cli_parse_positive(cmd, table[k].name, arg, table[k].unit, v) ? 1 : -1;
    }
    return 0;
}

int cli_experiment_apply(const cli_experiment *e, const char *cmd, bool from_params, idm_params *p)
{
    if (!isnan(e->rho_ratio) && !isnan(e->density)) {
        cli_error(cmd, "--rho-ratio and --density both given: give one");
        return 2;
    }
    if (!isnan(e->vi) && !isnan(e->drop_height)) {
        cli_error(cmd, "--vi and --drop-height both given: give one");
        return 2;
    }
    const char *missing = isnan(e->d) ? "--d (the projectile's diameter, m)"
                          : isnan(e->rho_ratio) && isnan(e->density)
                              ? "--rho-ratio or --density (the projectile's density)"
                          : isnan(e->vi) && isnan(e->drop_height) ? "--vi or --drop-height (its speed at contact)"
                                                                  : NULL;
    if (missing && !from_params) {
        cli_error(cmd, "%s is required", missing);
        return 2;
    }
    if (!isnan(e->drop_height) && !(p->integration.gravity > 0)) {
        cli_error(cmd, "--drop-height needs integration.gravity > 0");
        return 2;
    }
    /* through the key table, as --set impact.diameter=... would be */
    const double R = !isnan(e->density) ? e->density / p->material.grain_density : e->rho_ratio;
    const double vi = !isnan(e->drop_height) ? sqrt(2 * p->integration.gravity * e->drop_height) : e->vi;
    if ((!isnan(e->d) && !cli_set_number(cmd, p, "impact", "diameter", e->d)) ||
        (!isnan(R) && !cli_set_number(cmd, p, "impact", "density_ratio", R)) ||
        (!isnan(vi) && !cli_set_number(cmd, p, "impact", "impact_speed", vi)))
        return 2;
    return 0;
}
