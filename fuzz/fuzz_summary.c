/* Fuzz the summary rule: the input as a run's summary.json, in a run
 * folder, through the three readers that decide whether a run is a result
 * (run/run_folder.h): idm__summary_verify, idm__run_folder_state and the
 * analysis's idm_run_load.
 *
 * Oracles beyond the sanitizers: the three agree (the folder is finished
 * exactly when the summary verifies; the analysis loads a run only if it
 * verifies); a refusal says why; and an accepted summary, written again
 * sealed (idm__write_json_sealed, as a run writes it), verifies, and gives
 * the same compact text: sealing is a fixed point. */
#define _GNU_SOURCE
#include <cJSON.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "impactdem/analyze.h"
#include "io/io_internal.h"
#include "run/run_folder.h"

static char dir[512], path[600], again[600];

static void cleanup(void)
{
    unlink(path);
    unlink(again);
    rmdir(dir);
}

static void fail(const char *what)
{
    fprintf(stderr, "fuzz_summary: %s (%s)\n", what, idm_last_error());
    abort();
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    if (!dir[0]) {
        const char *base = access("/dev/shm", W_OK) == 0 ? "/dev/shm" : "/tmp";
        snprintf(dir, sizeof dir, "%s/idm-fuzz-summary-%ld", base, (long)getpid());
        if (mkdir(dir, 0700) != 0)
            fail("cannot make the run folder");
        snprintf(path, sizeof path, "%s/summary.json", dir);
        snprintf(again, sizeof again, "%s/resealed.json", dir);
        atexit(cleanup);
    }
    FILE *f = fopen(path, "wb");
    if (!f || fwrite(data, 1, size, f) != size || fclose(f) != 0)
        fail("cannot write the input");

    const idm_status verified = idm__summary_verify(path);
    if (verified != IDM_OK && (verified != IDM_ERR_FORMAT || !idm_last_error()[0]))
        fail("a refusal that is not IDM_ERR_FORMAT with a message");
    char why[1200];
    const idm__folder_state state = idm__run_folder_state(dir, why, sizeof why);
    if ((state == IDM__RUN_FINISHED) != (verified == IDM_OK) || (state != IDM__RUN_FINISHED && state != IDM__RUN_DAMAGED))
        fail("the folder's state disagrees with the summary rule");
    idm_run run;
    const idm_status loaded = idm_run_load(dir, &run);
    if (loaded == IDM_OK) {
        idm_run_free(&run);
        if (verified != IDM_OK)
            fail("the analysis loaded a summary the rule refuses");
    }
    if (verified != IDM_OK)
        return 0;

    /* accepted: sealed again as a run writes it, it verifies, and sealing a sealed record changes nothing */
    char *text = malloc(size + 1);
    if (!text)
        return 0;
    memcpy(text, data, size);
    text[size] = '\0';
    cJSON *root = cJSON_ParseWithOpts(text, NULL, 1);
    free(text);
    if (!root)
        fail("an accepted summary does not parse");
    const bool was_sealed = cJSON_GetObjectItemCaseSensitive(root, IDM__JSON_SEAL_KEY) != NULL;
    char *before = cJSON_PrintUnformatted(root);
    if (idm__write_json_sealed(again, root, "resealed summary") != IDM_OK)
        fail("cannot write the resealed summary");
    char *after = cJSON_PrintUnformatted(root);
    if (idm__summary_verify(again) != IDM_OK)
        fail("a summary sealed again does not verify");
    if (was_sealed && before && after && strcmp(before, after) != 0)
        fail("sealing a sealed summary changed it");
    free(before);
    free(after);
    cJSON_Delete(root);
    return 0;
}
