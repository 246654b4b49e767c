/* Internal to the program: "this experiment" on the command line, shared by
 * `plan` and `impact`: the projectile's diameter, its density (as a ratio to
 * the grains' or in kg/m^3) and its speed at contact (or the height it is
 * dropped from). */
#ifndef IMPACTDEM_CLI_EXPERIMENT_H
#define IMPACTDEM_CLI_EXPERIMENT_H

#include <stdbool.h>

#include "impactdem/params.h"

typedef struct cli_experiment {
    double d;            /* --d, m                                  */
    double rho_ratio;    /* --rho-ratio                              */
    double density;      /* --density, kg/m^3 (instead of --rho-ratio) */
    double vi;           /* --vi, m/s                                */
    double drop_height;  /* --drop-height, m (instead of --vi)       */
} cli_experiment;

enum { OPT_EXP_D = 1200, OPT_EXP_RHO, OPT_EXP_DENSITY, OPT_EXP_VI, OPT_EXP_DROP };

#define CLI_EXPERIMENT_OPTIONS                                   \
    {"d", required_argument, 0, OPT_EXP_D},                      \
    {"rho-ratio", required_argument, 0, OPT_EXP_RHO},            \
    {"density", required_argument, 0, OPT_EXP_DENSITY},          \
    {"vi", required_argument, 0, OPT_EXP_VI},                    \
    {"drop-height", required_argument, 0, OPT_EXP_DROP}

#define CLI_EXPERIMENT_HELP                                                                   \
    "  --d D                projectile diameter, m (required)\n"                             \
    "  --rho-ratio R        its density over the grains' (material.grain_density), or\n"     \
    "  --density RHO        its density, kg/m^3 (one of the two is required)\n"              \
    "  --vi V               its speed at first contact, m/s, or\n"                           \
    "  --drop-height H      the height it falls from, m: v_i = sqrt(2 g H) (one is required)\n"

void cli_experiment_init(cli_experiment *e);
/* 1 if opt is one of the options above (stored), 0 if not, -1 on a bad value (message printed). */
int cli_experiment_option(cli_experiment *e, const char *cmd, int opt, const char *arg);
/* Each quantity given exactly once, in range: writes impact.diameter,
 * density_ratio and impact_speed of p (with p's grain density and gravity);
 * prints what is missing or contradictory and returns 2, else 0. With
 * `from_params`, a quantity not given keeps p's value (a configuration may set it). */
int cli_experiment_apply(const cli_experiment *e, const char *cmd, bool from_params, idm_params *p);

#endif
