/* ini_keys: table-driven INI keys, shared by the modules that own sections of one INI file
 * (the host's configuration, host/config; the simulated world, sim/scenario).
 *
 * A section maps to a struct; its keys are a table of ini_keys_def (name, kind, offset in that
 * struct, value count and admissible range), ended by an entry whose name is NULL. ini_keys_set
 * parses one value into its field and says why it cannot ("'x' is not a finite number", "value
 * 4 outside [0, 2]", ...); which struct a section maps to, indexed sections ("obstacle3") and
 * cross-key rules are the owner's business. */
#ifndef COMMON_INI_KEYS_H
#define COMMON_INI_KEYS_H

#include <stddef.h>
#include <stdint.h>

#define IK_VALUES_MAX 8u /* the most numbers one key takes (IK_DBL/IK_RAD/...) */

/* IK_DBL: n doubles in [lo, hi]; IK_RAD: n degrees, stored as radians, in [lo, hi] rad;
 * IK_PERIOD: a rate in Hz in [lo, hi] into a uint32_t period in microseconds; IK_U64: an
 * unsigned integer (decimal, 0x hex or 0 octal) into a uint64_t; IK_BOOL: true/false, on/off,
 * 1/0 into a bool; IK_ENUM: one of the names of enums (index = value; "" entries are skipped)
 * into an int32_t; IK_STR: a string into a char array of n bytes (at most n - 1 characters);
 * IK_ENUM8: as IK_ENUM into a uint8_t; IK_U8/IK_U16/IK_U32: a decimal integer in [lo, hi];
 * IK_USEC: seconds in [lo, hi] into a uint64_t of microseconds; IK_MODULE: "all" (-1) or an
 * integer index in [lo, hi] into an int16_t. */
typedef enum {
    IK_DBL,
    IK_RAD,
    IK_PERIOD,
    IK_U64,
    IK_BOOL,
    IK_ENUM,
    IK_STR,
    IK_ENUM8,
    IK_U8,
    IK_U16,
    IK_U32,
    IK_USEC,
    IK_MODULE
} ini_keys_kind;

typedef struct {
    const char *name;
    ini_keys_kind kind;
    size_t off;               /* offset in the struct the section maps to */
    uint32_t n;               /* values expected (IK_DBL/IK_RAD); fewer are an error ... ;
                                IK_STR: size of the char array */
    uint32_t n_min;           /* ... unless n_min is set and at least n_min are given */
    double lo, hi;            /* admissible range of each value (after unit conversion) */
    const char *const *enums; /* IK_ENUM/IK_ENUM8: names, index = value, NULL-terminated */
} ini_keys_def;

/* Up to max finite numbers separated by blanks or commas; *n gets the count. 0, or -1 with the
 * reason in why. */
int ini_keys_parse_numbers(const char *s, double *out, uint32_t max, uint32_t *n, char *why,
                           size_t why_len);
/* Parse value into the field of key k in the struct at base. *n_given: how many values a
 * numeric key was given (others: 1). 0, or -1 with the reason in why. */
int ini_keys_set(void *base, const ini_keys_def *k, const char *value, uint32_t *n_given, char *why,
                 size_t why_len);
/* The key called name in table t (ended by a NULL name), or NULL. */
const ini_keys_def *ini_keys_find(const ini_keys_def *t, const char *name);
/* "<prefix><N>": N if N < max; -2 if N is out of range; -1 if name is not prefix + digits. */
int ini_keys_prefixed_index(const char *name, const char *prefix, uint32_t max);

#endif
