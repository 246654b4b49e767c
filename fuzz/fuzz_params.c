/* Fuzz the parameter parser: the input as an INI file (idm_params_load_ini),
 * as a --set string (idm_params_set) and as a sweep plan
 * (idm_sweep_plan_load): every configuration goes through the strict INI
 * reader of src/core/ini_file.h.
 *
 * Oracles beyond the sanitizers: a refused input leaves the parameters
 * untouched (the parser promises "nothing applied unless the whole file is
 * good"), and every accepted configuration survives the trip through its
 * own text form, as a bed file stores it (a value the parser accepts but
 * cannot read back would make `prepare` write a bed no one can load). */
#define _GNU_SOURCE
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fuzz_common.h"
#include "impactdem/params.h"
#include "impactdem/sweep.h"

static FILE *null_out;

/* Every entry formatted, re-applied to the defaults, must give the same text. */
static void check_round_trip(const idm_params *p)
{
    idm_params back;
    idm_params_default(&back);
    const char *section, *key;
    char value[128], again[128];
    for (int i = 0; idm_params_entry(p, i, &section, &key, value, sizeof value); i++) {
        if (idm_params_set_value(&back, section, key, value, "round trip") != IDM_OK) {
            fprintf(stderr, "accepted value does not read back: %s.%s = %s: %s\n", section, key, value,
                    idm_last_error());
            abort();
        }
    }
    for (int i = 0; idm_params_entry(p, i, &section, &key, value, sizeof value); i++) {
        idm_params_entry(&back, i, &section, &key, again, sizeof again);
        if (strcmp(value, again) != 0) { /* bed.seed too: integers are parsed as integers */
            fprintf(stderr, "round trip changed %s.%s: %s -> %s\n", section, key, value, again);
            abort();
        }
    }
}

static void check_refusal(idm_status st, const idm_params *p, const idm_params *before)
{
    if (st == IDM_OK) {
        check_round_trip(p);
        (void)idm_params_validate(p);
        idm_params_print_ini(p, null_out);
        return;
    }
    if (st != IDM_ERR_CONFIG) {
        fprintf(stderr, "unexpected status %d: %s\n", (int)st, idm_last_error());
        abort();
    }
    if (memcmp(p, before, sizeof *p) != 0) {
        fprintf(stderr, "a refused input changed the parameters: %s\n", idm_last_error());
        abort();
    }
    if (idm_last_error()[0] == '\0') {
        fprintf(stderr, "refused without a message\n");
        abort();
    }
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    if (!null_out)
        null_out = fopen("/dev/null", "w");
    idm_params p, before;

    /* as an INI file */
    memset(&p, 0, sizeof p); /* padding too: compared bytewise below */
    idm_params_default(&p);
    before = p;
    idm_status st = idm_params_load_ini(&p, idm__fuzz_file("fuzz.ini", data, size));
    check_refusal(st, &p, &before);

    /* as one --set assignment (bytes up to the first NUL) */
    char *text = malloc(size + 1);
    if (!text)
        return 0;
    memcpy(text, data, size);
    text[size] = '\0';
    memset(&p, 0, sizeof p);
    idm_params_default(&p);
    before = p;
    st = idm_params_set(&p, text);
    check_refusal(st, &p, &before);
    free(text);

    /* as a sweep plan: the same strict reader, continuation lines allowed */
    idm_sweep_plan plan;
    st = idm_sweep_plan_load(idm__fuzz_file("fuzz.ini", data, size), &plan);
    if (st == IDM_OK) {
        if (plan.n_runs < 1 || plan.n_beds < 1 || plan.n_runs > IDM_SWEEP_MAX_RUNS) {
            fprintf(stderr, "fuzz_params: an accepted plan with %d runs on %d beds\n", plan.n_runs, plan.n_beds);
            abort();
        }
        idm_sweep_plan_free(&plan);
    } else if ((st != IDM_ERR_CONFIG && st != IDM_ERR_MEMORY) || !idm_last_error()[0]) {
        fprintf(stderr, "fuzz_params: a plan refused with status %d: %s\n", (int)st, idm_last_error());
        abort();
    }
    return 0;
}
