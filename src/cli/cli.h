/* Internal to the command-line program: shared option handling. */
#ifndef IMPACTDEM_CLI_H
#define IMPACTDEM_CLI_H

#include <stdbool.h>
#include <stdio.h>

#include "impactdem/params.h"

#define IDM_MAX_SETS 64

/* Options every command takes: --config F, --set s.k=v, --json, --quiet, --threads N. */
typedef struct cli_common {
    const char *config;
    const char *sets[IDM_MAX_SETS];
    int nsets;
    bool json, quiet;
    int threads;           /* -1: not given */
} cli_common;

enum { OPT_CONFIG = 1000, OPT_SET, OPT_JSON, OPT_QUIET, OPT_THREADS, OPT_HELP };

#define CLI_COMMON_OPTIONS                                          \
    {"config", required_argument, 0, OPT_CONFIG},                   \
    {"set", required_argument, 0, OPT_SET},                         \
    {"json", no_argument, 0, OPT_JSON},                             \
    {"quiet", no_argument, 0, OPT_QUIET},                           \
    {"threads", required_argument, 0, OPT_THREADS},                 \
    {"help", no_argument, 0, OPT_HELP}

#define CLI_COMMON_HELP                                                        \
    "  --config FILE        INI file of parameters (see `impactdem config`)\n" \
    "  --set SEC.KEY=VALUE  override one parameter (repeatable)\n"            \
    "  --threads N          OpenMP threads (default: all cores)\n"            \
    "  --json               machine-readable output on stdout\n"              \
    "  --quiet              no progress output\n"                             \
    "  --help               this text\n"

/* Handle a common option; returns 1 if handled, 0 if not common, -1 on error
 * (message printed), 2 if --help was asked. */
int cli_common_option(cli_common *c, int opt, const char *arg);

/* Defaults, then --config, then --set, then --threads; validated. Prints the
 * error and returns the exit code (2) on failure, 0 on success. A thread
 * count above the processors this process may use is capped to them, with
 * a warning (cli_cap_threads). */
int cli_load_params(const cli_common *c, idm_params *p);
/* The same from `base` instead of the defaults (impact: the bed's own). */
int cli_load_params_from(const cli_common *c, const idm_params *base, idm_params *p);
/* The roots of the AVX-512 pass the environment asks for (IDM_ROOTS =
 * auto|hardware|fma; the same bits either way): false, with the error
 * printed, for another value. cli_load_params applies it. */
bool cli_roots(idm_roots *roots);
/* OpenMP threads for a run asked for as `threads` (0: the OpenMP default,
 * OMP_NUM_THREADS or all processors): at most the processors available;
 * more only slow a run down (each step ends at a barrier that waits for
 * the slowest thread), so they are capped with a warning naming `option`. */
int cli_cap_threads(int threads, const char *option);

/* Set `section.key` of p to a number given on the command line, through the
 * key table (its type and range: `impact --d -1` is refused as
 * `impact.diameter = -1` is); prints the error (command named) and returns
 * false if refused. */
bool cli_set_number(const char *command, idm_params *p, const char *section, const char *key, double v);

/* Parse a number argument of an option; prints an error naming the option. */
bool cli_parse_double(const char *option, const char *arg, double *out);
/* As cli_parse_double, and > 0: otherwise "impactdem CMD: error: OPTION must be > 0[ (UNIT)]" (unit may be NULL) */
bool cli_parse_positive(const char *cmd, const char *option, const char *arg, const char *unit, double *out);
bool cli_parse_int(const char *option, const char *arg, long *out);

/* The one way the program reports an error: "impactdem COMMAND: error:
 * MESSAGE" on stderr (command NULL: "impactdem: error: ..."), the first
 * message kept for the JSON error object (cli_finish). Returns 2. */
int cli_error(const char *command, const char *fmt, ...) __attribute__((format(printf, 2, 3)));
/* Report a failure from the library: cli_error with idm_last_error(), and the exit code. */
int cli_report(const char *command, int status);
/* The same for a failure reading an input the user named (a bed, a
 * trajectory, a data file, a run folder): one that cannot be read at all
 * (IDM_ERR_IO: missing, not a regular file) is bad input too, exit 2. */
int cli_report_input(const char *command, int status);
/* getopt's '?' (an unknown option, or one without its argument): names it,
 * prints the help on stderr, returns 2. */
int cli_usage_error(const char *command, char **argv, const char *help);

/* --json: main() looks for it before the command parses its options, so an
 * error found before --json is reached is still reported as JSON. */
void cli_set_json(bool on);
/* Print a command's JSON result on stdout (and free it): one object, and
 * cli_finish adds none. */
struct cJSON;
void cli_print_json(struct cJSON *obj);
void cli_print_json_text(const char *text);
/* The command's exit code, after writing {"error": ..., "exit": rc} on
 * stdout when --json was given, the command failed and printed no JSON:
 * with --json every outcome is one JSON object on stdout. */
int cli_finish(int rc);

/* Whether progress output goes to a terminal. */
bool cli_is_tty(void);

/* Run gnuplot in `outdir` on NAME.gp for each of the `n` names (NAME.png),
 * if it is on PATH (cli_gnuplot.c); a script that fails is a warning on
 * `log` (may be NULL), not an error. Returns the number drawn (-1: no
 * gnuplot, or a folder name too long for the command). */
int cli_gnuplot(const char *outdir, const char *const *names, int n, FILE *log);
/* idm_analysis_write_figures, then gnuplot on its scripts (the PNGs). */
struct idm_run_set;
struct idm_analysis;
idm_status cli_analysis_figures(const struct idm_run_set *set, const struct idm_analysis *a, const char *outdir,
                                FILE *log);

/* The text of the program's data file `name` (a path under
 * share/impactdem/, e.g. "plans/quick.ini"; cli_data.c says where it is
 * looked for), malloc'd; NULL with the error printed. */
char *cli_data_read(const char *name);

/* The program's exit code for a library status: 0 for IDM_OK, 2 for input
 * the user can fix (configuration, arguments, bad files), 1 otherwise. */
int cli_exit_code(idm_status status);

/* SIGINT and SIGTERM (cli_signals.c): caught from cli_signals_catch to the
 * matching cli_signals_release (nested pairs allowed); meanwhile
 * cli_stop_requested (the library's stop callback: impact, preparation,
 * sweep) returns true once one came, and cli_signal_caught which. */
void cli_signals_catch(void);
void cli_signals_release(void);
int cli_signal_caught(void);
bool cli_stop_requested(void *unused);

int cmd_collide(int argc, char **argv);
int cmd_config(int argc, char **argv);
int cmd_model(int argc, char **argv);
int cmd_fit(int argc, char **argv);
int cmd_analyze(int argc, char **argv);
int cmd_prepare(int argc, char **argv);
int cmd_impact(int argc, char **argv);
int cmd_bench(int argc, char **argv);
int cmd_demo(int argc, char **argv);
int cmd_inspect(int argc, char **argv);
int cmd_export(int argc, char **argv);
int cmd_render(int argc, char **argv);
int cmd_sweep(int argc, char **argv);
int cmd_reproduce(int argc, char **argv);
int cmd_movie(int argc, char **argv);
int cmd_import(int argc, char **argv);
int cmd_plan(int argc, char **argv);

/* Options of pictures and movies (src/cli/cmd_movie.c), taken by `movie`,
 * `impact` and `demo`. */
struct idm_movie_options;
enum { OPT_FPS = 1100, OPT_COLOR, OPT_COLOR_RANGE, OPT_WIDTH_PX };
#define CLI_VIEW_OPTIONS                                          \
    {"fps", required_argument, 0, OPT_FPS},                       \
    {"color", required_argument, 0, OPT_COLOR},                   \
    {"color-range", required_argument, 0, OPT_COLOR_RANGE},       \
    {"width-px", required_argument, 0, OPT_WIDTH_PX}
#define CLI_VIEW_HELP                                                                       \
    "  --color MODE         colour grains by speed (default), pressure, id or spin (the\n"  \
    "                       angular velocity of a frictional run's grains, rad/s)\n"        \
    "  --color-range LO:HI  one colour range for every frame (default: speed 0 to v_i,\n"   \
    "                       pressure 0 to twice the hydrostatic pressure at the floor,\n"   \
    "                       spin -v_i/r to v_i/r, r the mean grain radius)\n"              \
    "  --width-px N         picture width, even, 16 to 4096 (default 960)\n"                \
    "  --fps N              frames per second of the movie (default 25)\n"
/* Handle a view option: 1 handled, 0 not a view option, -1 error (printed).
 * `scan` (may be NULL: refused) is set by --color-range scan. */
int cli_view_option(const char *command, struct idm_movie_options *v, bool *scan, int opt, const char *arg);

/* Bed-reading commands (src/cli/cli_bed.c). Load a bed file, printing the
 * error; returns 0 or the exit code (2 also for a missing file). */
struct idm_bed;
int cli_load_bed(const char *command, const char *path, struct idm_bed *bed);
/* Exactly one positional argument, the bed file, at argv[first]; refuses
 * --config/--set. Returns 0 or the exit code (message printed). */
int cli_bed_arguments(const char *command, const cli_common *c, int argc, char **argv, int first,
                      const char **path, const char *help);

#endif
