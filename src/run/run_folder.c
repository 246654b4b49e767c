/* Run folders: their state, and whether a summary is a result
 * (run_folder.h). */
#include "run/run_folder.h"

#include <cJSON.h>
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

#include "core/fail.h"
#include "impactdem/movie.h"
#include "io/io_internal.h"

#define MAX_SUMMARY_BYTES (16u << 20)

/* What a summary written before summaries were sealed must carry to count:
 * the numbers every analysis reads, and the record of how it was made. */
static const char *const LEGACY_NUMBERS[] = {"delta", "t_s", "v_i", "h", "H", "rise", "d", "rho_ratio",
                                             "grain_density", "grain_diameter", "gravity", "projectile_mass",
                                             "steps"};
static const char *const LEGACY_STRINGS[] = {"stop_reason", "program_version"};

idm_status idm__summary_check(cJSON *root, const char *path)
{
    if (!cJSON_IsObject(root))
        return idm_fail(IDM_ERR_FORMAT, "run summary '%s' is not a JSON object (truncated or damaged)", path);
    const int seal = idm__json_seal_verify(root);
    if (seal > 0)
        return IDM_OK;
    if (seal < 0)
        return idm_fail(IDM_ERR_FORMAT, "run summary '%s' fails its checksum: it was altered or damaged after the run "
                                        "wrote it", path);
    for (size_t k = 0; k < sizeof LEGACY_NUMBERS / sizeof LEGACY_NUMBERS[0]; k++) {
        const cJSON *v = cJSON_GetObjectItemCaseSensitive(root, LEGACY_NUMBERS[k]);
        if (!cJSON_IsNumber(v) || !isfinite(v->valuedouble))
            return idm_fail(IDM_ERR_FORMAT, "run summary '%s' (unsealed: written before summaries were sealed) has no "
                                            "finite number '%s'", path, LEGACY_NUMBERS[k]);
    }
    for (size_t k = 0; k < sizeof LEGACY_STRINGS / sizeof LEGACY_STRINGS[0]; k++)
        if (!cJSON_IsString(cJSON_GetObjectItemCaseSensitive(root, LEGACY_STRINGS[k])))
            return idm_fail(IDM_ERR_FORMAT, "run summary '%s' (unsealed: written before summaries were sealed) has no "
                                            "string '%s'", path, LEGACY_STRINGS[k]);
    if (!cJSON_IsObject(cJSON_GetObjectItemCaseSensitive(root, "parameters")))
        return idm_fail(IDM_ERR_FORMAT, "run summary '%s' (unsealed: written before summaries were sealed) has no "
                                        "'parameters' object", path);
    return IDM_OK;
}

idm_status idm__summary_verify(const char *path)
{
    char *text;
    idm_status st = idm__input_read(path, "run summary", MAX_SUMMARY_BYTES, &text, NULL);
    if (st != IDM_OK)
        return st == IDM_ERR_MEMORY ? st : IDM_ERR_FORMAT;
    cJSON *root = cJSON_ParseWithOpts(text, NULL, 1); /* the whole text: junk after the object is damage */
    free(text);
    st = idm__summary_check(root, path);
    cJSON_Delete(root);
    return st;
}

const char *idm__run_state_name(idm__folder_state state)
{
    switch (state) {
    case IDM__RUN_NONE: return "empty";
    case IDM__RUN_FINISHED: return "finished";
    case IDM__RUN_DAMAGED: return "damaged";
    case IDM__RUN_FAILED: return "failed";
    case IDM__RUN_INTERRUPTED: return "interrupted";
    case IDM__RUN_STARTED: return "started";
    case IDM__RUN_BLOCKED: return "blocked";
    }
    return "unknown";
}

static void say(char *why, size_t size, const char *fmt, const char *dir, const char *detail)
{
    if (why)
        snprintf(why, size, fmt, dir, detail);
}

idm__folder_state idm__run_folder_state(const char *dir, char *why, size_t size)
{
    static const char *const FILES[] = {"summary.json", "failed.json", "checkpoint.h5", "series.csv", "series.h5",
                                        ("frames/" IDM_FRAMES_FILE), IDM_MOVIE_FILE};
    enum { F_SUMMARY, F_FAILED, F_CHECKPOINT, F_SERIES, F_SERIES_H5, F_FRAMES, F_MOVIE, N_FILES };
    bool present[N_FILES];
    char path[4200];
    struct stat sb;
    if (why && size)
        why[0] = '\0';
    if (stat(dir, &sb) != 0 || !S_ISDIR(sb.st_mode)) {
        say(why, size, "no run folder '%s'%s", dir, "");
        return IDM__RUN_NONE;
    }
    for (int k = 0; k < N_FILES; k++) {
        snprintf(path, sizeof path, "%s/%s", dir, FILES[k]);
        present[k] = lstat(path, &sb) == 0;
        if (present[k] && !S_ISREG(sb.st_mode)) {
            if (why)
                snprintf(why, size, "'%s' is %s, not a regular file", path, idm__file_kind(sb.st_mode));
            return IDM__RUN_BLOCKED;
        }
    }
    if (present[F_SUMMARY]) {
        snprintf(path, sizeof path, "%s/summary.json", dir);
        if (idm__summary_verify(path) != IDM_OK) {
            if (why)
                snprintf(why, size, "%s", idm_last_error());
            return IDM__RUN_DAMAGED;
        }
        say(why, size, "'%s' holds a finished run (summary.json)%s", dir, "");
        return IDM__RUN_FINISHED;
    }
    if (present[F_FAILED]) {
        say(why, size, "'%s' holds a failed run (failed.json)%s", dir, "");
        return IDM__RUN_FAILED;
    }
    if (present[F_CHECKPOINT]) {
        say(why, size, "'%s' holds an interrupted run (checkpoint.h5)%s", dir, "");
        return IDM__RUN_INTERRUPTED;
    }
    for (int k = F_SERIES; k < N_FILES; k++)
        if (present[k]) {
            say(why, size, "'%s' holds the start of a run (%s, no checkpoint to resume from)", dir, FILES[k]);
            return IDM__RUN_STARTED;
        }
    say(why, size, "'%s' holds no run%s", dir, "");
    return IDM__RUN_NONE;
}
