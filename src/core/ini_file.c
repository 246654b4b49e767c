/* The strict INI reader (ini_file.h): libinih parses, fed line by line from
 * memory by a reader that first decides whether the line may be parsed.
 *
 * The reader mirrors libinih 55's own classification of a line (after
 * skipping leading blanks: a comment if it starts with ; or #; else, if a
 * key was read since the last section header and the line is indented, a
 * continuation of that key; else a section header if it starts with [;
 * else a key), so that it knows what the parser will do with the line
 * before the parser does it. (Rejected: setting libinih's global
 * `ini_allow_multiline` to false, which Debian's build exports: it is
 * process-wide state, and sweep plans do take continuation lines.)
 */
#include "core/ini_file.h"

#include <ini.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "io/file_rules.h"

typedef struct seen {
    char section[64], key[64]; /* key "" for a section header */
    int line;
} seen;

typedef struct reader {
    const char *path, *what;
    unsigned flags;
    const char *text;
    size_t len, pos;
    int line;            /* the line the parser has been given last */
    bool continued;      /* that line continues the previous key     */
    bool key_seen;       /* a key was read since the section header  */
    char section[64];    /* the current section, and its header line */
    int section_line;
    char last_key[64];   /* the key read last, and its line          */
    int last_key_line;
    seen *seen;
    int n_seen, cap_seen;
    idm_status status;   /* the first problem, and its line          */
    int error_line;
    idm__ini_handler handler;
    void *user;
} reader;

static idm_status problem(reader *r, idm_status st)
{
    if (r->status == IDM_OK) {
        r->status = st;
        r->error_line = r->line;
    }
    return st;
}

/* The line of an earlier (section, key), or 0; remembered if new. */
static int first_seen(reader *r, const char *section, const char *key)
{
    for (int i = 0; i < r->n_seen; i++)
        if (strcmp(r->seen[i].section, section) == 0 && strcmp(r->seen[i].key, key) == 0)
            return r->seen[i].line;
    if (r->n_seen == r->cap_seen) {
        int cap = r->cap_seen ? 2 * r->cap_seen : 32;
        seen *s = realloc(r->seen, (size_t)cap * sizeof *s);
        if (!s) {
            problem(r, idm_fail(IDM_ERR_MEMORY, "out of memory reading %s '%s'", r->what, r->path));
            return 0;
        }
        r->seen = s;
        r->cap_seen = cap;
    }
    seen *s = &r->seen[r->n_seen++];
    snprintf(s->section, sizeof s->section, "%s", section);
    snprintf(s->key, sizeof s->key, "%s", key);
    s->line = r->line;
    return 0;
}

static const char *skip_blanks(const char *s, const char *end)
{
    while (s < end && (*s == ' ' || *s == '\t' || *s == '\r'))
        s++;
    return s;
}

/* Checks line [s, end) (without its '\n') as libinih will see it. */
static void check_line(reader *r, const char *s, const char *end)
{
    const char *nul = memchr(s, '\0', (size_t)(end - s));
    if (nul) {
        problem(r, idm_fail(IDM_ERR_CONFIG, "%s:%d: a NUL byte at column %d: not a text file (the rest of the line "
                                            "would be lost)", r->path, r->line, (int)(nul - s) + 1));
        return;
    }
    const char *start = skip_blanks(s, end);
    if (r->line == 1 && end - s >= 3 && memcmp(s, "\xEF\xBB\xBF", 3) == 0) /* libinih skips a UTF-8 BOM */
        start = skip_blanks(s + 3, end);
    r->continued = false;
    if (start == end || *start == ';' || *start == '#')
        return;
    if (r->key_seen && start > s) {
        if (r->flags & IDM__INI_CONTINUATION) {
            r->continued = true;
            return;
        }
        problem(r, idm_fail(IDM_ERR_CONFIG, "%s:%d: indented line after '%s' (line %d): it would be read as a new "
                                            "value of '%s', replacing the one given; remove the indentation",
                            r->path, r->line, r->last_key, r->last_key_line, r->last_key));
        return;
    }
    if (*start == '[') {
        const char *close = memchr(start, ']', (size_t)(end - start));
        if (!close)
            return; /* malformed: libinih says so */
        snprintf(r->section, sizeof r->section, "%.*s", (int)(close - start - 1), start + 1);
        r->section_line = r->line;
        r->key_seen = false;
        const int first = first_seen(r, r->section, "");
        if (first)
            problem(r, idm_fail(IDM_ERR_CONFIG, "%s:%d: section [%s] is given twice (first at line %d): write each "
                                                "section once", r->path, r->line, r->section, first));
        return;
    }
    const char *sep = start;
    while (sep < end && *sep != '=' && *sep != ':')
        sep++;
    if (sep == end)
        return; /* malformed: libinih says so */
    const char *name_end = sep;
    while (name_end > start && (name_end[-1] == ' ' || name_end[-1] == '\t'))
        name_end--;
    snprintf(r->last_key, sizeof r->last_key, "%.*s", (int)(name_end - start), start);
    r->last_key_line = r->line;
    r->key_seen = true;
}

static char *read_line(char *str, int num, void *stream)
{
    reader *r = stream;
    if (r->status != IDM_OK || r->pos >= r->len)
        return NULL; /* the end, or a problem: stop the parse */
    const char *s = r->text + r->pos, *nl = memchr(s, '\n', r->len - r->pos);
    const char *end = nl ? nl : r->text + r->len;
    r->pos = (size_t)(end - r->text) + (nl != NULL);
    r->line++;
    if (end - s > num - 2) {
        problem(r, idm_fail(IDM_ERR_CONFIG, "%s:%d: line longer than %d characters%s", r->path, r->line, num - 2,
                            r->flags & IDM__INI_CONTINUATION ? " (split a list over indented continuation lines)"
                                                             : ""));
        return NULL;
    }
    check_line(r, s, end);
    if (r->status != IDM_OK)
        return NULL;
    memcpy(str, s, (size_t)(end - s));
    str[end - s] = '\n';
    str[end - s + 1] = '\0';
    return str;
}

static int on_entry(void *user, const char *section, const char *name, const char *value)
{
    reader *r = user;
    if (r->status != IDM_OK)
        return 0;
    if (name == NULL) /* a section header alone (libinih builds that call it) */
        return 1;
    if (!r->continued) {
        const int first = first_seen(r, section, name);
        if (r->status != IDM_OK)
            return 0;
        if (first) {
            problem(r, idm_fail(IDM_ERR_CONFIG, "%s:%d: '%s' is given twice in [%s] (first at line %d)", r->path,
                                r->line, name, section, first));
            return 0;
        }
    }
    char where[600];
    snprintf(where, sizeof where, "%s:%d", r->path, r->line);
    idm__ini_entry e = {section, name, value, where, r->line, r->section_line, r->continued};
    idm_status st = r->handler(r->user, &e);
    if (st != IDM_OK) {
        problem(r, st);
        return 0;
    }
    return 1;
}

idm_status idm__ini_read(const char *path, const char *what, unsigned flags, idm__ini_handler handler, void *user)
{
    char *text;
    size_t len;
    idm_status st = idm__input_read(path, what, IDM__INI_MAX_BYTES, &text, &len);
    if (st != IDM_OK)
        return st == IDM_ERR_MEMORY ? st : IDM_ERR_CONFIG; /* the message names the file and why */
    reader r = {.path = path, .what = what, .flags = flags, .text = text, .len = len, .status = IDM_OK,
                .handler = handler, .user = user};
    const int rc = ini_parse_stream(read_line, &r, on_entry, &r);
    free(text);
    free(r.seen);
    /* libinih goes on after a malformed line: whichever problem came first */
    if (rc > 0 && (r.status == IDM_OK || rc < r.error_line))
        return idm_fail(IDM_ERR_CONFIG, "%s:%d: malformed line (expected [section] or key = value)", path, rc);
    if (r.status != IDM_OK)
        return r.status;
    if (rc < 0)
        return idm_fail(IDM_ERR_MEMORY, "out of memory parsing %s '%s'", what, path);
    return IDM_OK;
}
