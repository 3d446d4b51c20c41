#include "common/ini_keys.h"

#include <errno.h>
#include <math.h>
#include <stdbool.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define DEG2RAD 0.017453292519943295

int ini_keys_parse_numbers(const char *s, double *out, uint32_t max, uint32_t *n, char *why,
                           size_t why_len)
{
    *n = 0;
    for (;;) {
        while (*s == ' ' || *s == '\t' || *s == ',') s++;
        if (*s == '\0') return 0;
        char *end;
        errno = 0;
        const double v = strtod(s, &end);
        if (end == s || errno != 0 || !isfinite(v)) {
            snprintf(why, why_len, "'%.40s' is not a finite number", s);
            return -1;
        }
        if (*end != '\0' && *end != ' ' && *end != '\t' && *end != ',') {
            snprintf(why, why_len, "junk after number: '%.40s'", end);
            return -1;
        }
        if (*n == max) {
            snprintf(why, why_len, "more than %u values", (unsigned)max);
            return -1;
        }
        out[(*n)++] = v;
        s = end;
    }
}

int ini_keys_set(void *base, const ini_keys_def *k, const char *value, uint32_t *n_given, char *why,
                 size_t why_len)
{
    *n_given = 1;
    char *p = (char *)base + k->off;
    switch (k->kind) {
    case IK_STR:
        if (strlen(value) >= k->n) {
            snprintf(why, why_len, "longer than %u characters", (unsigned)k->n - 1u);
            return -1;
        }
        snprintf(p, k->n, "%s", value);
        return 0;
    case IK_BOOL:
        if (!strcmp(value, "true") || !strcmp(value, "on") || !strcmp(value, "1"))
            *(bool *)p = true;
        else if (!strcmp(value, "false") || !strcmp(value, "off") || !strcmp(value, "0"))
            *(bool *)p = false;
        else {
            snprintf(why, why_len, "'%s' is not a boolean (true/false, on/off, 1/0)", value);
            return -1;
        }
        return 0;
    case IK_ENUM:
    case IK_ENUM8: {
        char names[128] = "";
        for (int32_t i = 0; k->enums[i]; i++) {
            if (!k->enums[i][0]) continue;
            if (!strcmp(value, k->enums[i])) {
                if (k->kind == IK_ENUM8)
                    *(uint8_t *)p = (uint8_t)i;
                else
                    *(int32_t *)p = i;
                return 0;
            }
            const size_t used = strlen(names);
            snprintf(names + used, sizeof names - used, "%s%s", used ? ", " : "", k->enums[i]);
        }
        snprintf(why, why_len, "'%s' is not one of the admitted names (%s)", value, names);
        return -1;
    }
    case IK_U8:
    case IK_U16:
    case IK_U32:
    case IK_MODULE: {
        if (k->kind == IK_MODULE && !strcmp(value, "all")) {
            *(int16_t *)p = -1;
            return 0;
        }
        char *end;
        errno = 0;
        const unsigned long long v = strtoull(value, &end, 10);
        if (end == value || *end != '\0' || errno != 0 || value[0] < '0' || value[0] > '9' ||
            (double)v < k->lo || (double)v > k->hi) {
            snprintf(why, why_len, "'%s' is not %san integer in %.0f..%.0f", value,
                     k->kind == IK_MODULE ? "'all' or " : "", k->lo, k->hi);
            return -1;
        }
        if (k->kind == IK_U8)
            *(uint8_t *)p = (uint8_t)v;
        else if (k->kind == IK_U16)
            *(uint16_t *)p = (uint16_t)v;
        else if (k->kind == IK_U32)
            *(uint32_t *)p = (uint32_t)v;
        else
            *(int16_t *)p = (int16_t)v;
        return 0;
    }
    case IK_U64: {
        char *end;
        errno = 0;
        const unsigned long long v = strtoull(value, &end, 0);
        if (end == value || *end != '\0' || errno != 0 || value[0] == '-') {
            snprintf(why, why_len, "'%s' is not an unsigned integer", value);
            return -1;
        }
        *(uint64_t *)p = (uint64_t)v;
        return 0;
    }
    case IK_DBL:
    case IK_RAD:
    case IK_PERIOD:
    case IK_USEC: {
        double v[IK_VALUES_MAX];
        uint32_t n;
        const uint32_t max = k->n < IK_VALUES_MAX ? k->n : IK_VALUES_MAX;
        if (ini_keys_parse_numbers(value, v, max, &n, why, why_len)) return -1;
        /* e.g. an obstacle's size_m takes 1..3 values (sphere: 1); its owner checks the count. */
        if (n != k->n && !(k->n_min && n >= k->n_min)) {
            snprintf(why, why_len, "expected %u value(s), got %u", (unsigned)k->n, (unsigned)n);
            return -1;
        }
        *n_given = n;
        for (uint32_t i = 0; i < n; i++) {
            const double x = k->kind == IK_RAD ? v[i] * DEG2RAD : v[i];
            if (x < k->lo || x > k->hi) {
                snprintf(why, why_len, "value %g outside [%g, %g]", v[i],
                         k->kind == IK_RAD ? k->lo / DEG2RAD : k->lo,
                         k->kind == IK_RAD ? k->hi / DEG2RAD : k->hi);
                return -1;
            }
            if (k->kind == IK_PERIOD)
                *(uint32_t *)p = (uint32_t)lround(1e6 / x);
            else if (k->kind == IK_USEC)
                *(uint64_t *)p = (uint64_t)llround(x * 1e6);
            else
                ((double *)p)[i] = x;
        }
        for (uint32_t i = n; i < k->n && k->kind == IK_DBL; i++) ((double *)p)[i] = 0.0;
        return 0;
    }
    }
    return -1;
}

const ini_keys_def *ini_keys_find(const ini_keys_def *t, const char *name)
{
    for (; t->name; t++)
        if (!strcmp(t->name, name)) return t;
    return NULL;
}

int ini_keys_prefixed_index(const char *name, const char *prefix, uint32_t max)
{
    const size_t n = strlen(prefix);
    if (strncmp(name, prefix, n) || name[n] < '0' || name[n] > '9') return -1;
    char *end;
    errno = 0;
    const unsigned long i = strtoul(name + n, &end, 10);
    if (*end != '\0') return -1;
    return (errno == 0 && i < max) ? (int)i : -2;
}
