/* Internal: a number as messages show it. Parameter texts hold %.17g
 * (exact, so that they compare as text), which prints 9.8 as
 * 9.8000000000000007; a message gives the fewest digits that read back as
 * the same double. Text that is not one number is shown as it is. */
#ifndef IMPACTDEM_SRC_UTIL_NUMBER_TEXT_H
#define IMPACTDEM_SRC_UTIL_NUMBER_TEXT_H

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static inline const char *idm__number_shown(const char *v, size_t n, char *buf, size_t size)
{
    char text[64];
    snprintf(text, sizeof text, "%.*s", (int)(n < sizeof text ? n : sizeof text - 1), v);
    char *end;
    const double x = strtod(text, &end);
    if (end == text || *end || !isfinite(x) || strpbrk(text, "xX")) {
        snprintf(buf, size, "%s", text);
        return buf;
    }
    snprintf(buf, size, "%.15g", x);
    if (strtod(buf, NULL) != x)
        snprintf(buf, size, "%.17g", x);
    return buf;
}

#endif
