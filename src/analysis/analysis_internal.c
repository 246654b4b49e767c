/* The small helpers of src/analysis (analysis_internal.h). */
#include "analysis/analysis_internal.h"

#include <cJSON.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "core/fail.h"
#include "core/input_file.h"

#define IDM__MAX_JSON_BYTES (16u << 20)

char *idm__strdup(const char *s)
{
    size_t n = strlen(s) + 1;
    char *r = malloc(n);
    if (r)
        memcpy(r, s, n);
    return r;
}

char *idm__path_join(const char *a, const char *b)
{
    size_t na = strlen(a), nb = strlen(b);
    while (na > 1 && a[na - 1] == '/')
        na--;
    char *r = malloc(na + nb + 2);
    if (!r)
        return NULL;
    memcpy(r, a, na);
    r[na] = '/';
    memcpy(r + na + 1, b, nb + 1);
    return r;
}

bool idm__same_value(double a, double b)
{
    return fabs(a - b) <= 1e-6 * fmax(fabs(a), fabs(b));
}

idm_status idm__read_json(const char *dir, const char *name, char **path, cJSON **json)
{
    *json = NULL;
    *path = idm__path_join(dir, name);
    if (!*path)
        return idm_fail(IDM_ERR_MEMORY, "no memory for paths");
    char *text = NULL;
    idm_status st = idm__input_read(*path, "file", IDM__MAX_JSON_BYTES, &text, NULL); /* the input rule */
    if (st != IDM_OK) {
        free(*path);
        *path = NULL;
        return st;
    }
    *json = cJSON_ParseWithOpts(text, NULL, 1); /* the whole text: junk after the object is damage */
    free(text);
    return IDM_OK;
}
