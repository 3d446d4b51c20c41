#include "sim/scenario/scen_file.h"

#include <errno.h>
#include <ini.h>
#include <stdbool.h>
#include <stdio.h>
#include <string.h>

/* One key to its owner: the controller's sections, else the world's, else neither. */
static int set_value(scen_file *f, const char *section, const char *key, const char *value,
                     char *why, size_t why_len)
{
    int rc = host_config_set_key(&f->ctrl, section, key, value, why, why_len);
    if (rc == HOST_CONFIG_NOT_MINE) rc = scen_set_key(&f->world, section, key, value, why, why_len);
    if (rc == SCEN_NOT_MINE) {
        char world[128];
        scen_sections(world, sizeof world);
        snprintf(why, why_len, "unknown section [%.32s] (controller: %s; world: %s)", section,
                 HOST_CONFIG_SECTIONS, world);
        return -1;
    }
    return rc;
}

#define SEEN_MAX 256u

typedef struct {
    scen_file *f;
    char why[256];
    bool failed;
    uint32_t n_seen;
    char seen[SEEN_MAX][64];
} load_ctx;

static int on_ini_value(void *user, const char *section, const char *name, const char *value)
{
    load_ctx *c = user;
    char why[256];
    char id[64];
    snprintf(id, sizeof id, "%s.%s", section, name);
    int rc = 0;
    for (uint32_t i = 0; i < c->n_seen; i++) {
        if (!strcmp(c->seen[i], id)) {
            snprintf(why, sizeof why, "duplicate key '%s' in [%s]", name, section);
            rc = -1;
        }
    }
    if (rc == 0 && c->n_seen == SEEN_MAX) {
        snprintf(why, sizeof why, "more than %u keys", (unsigned)SEEN_MAX);
        rc = -1;
    }
    if (rc == 0) {
        snprintf(c->seen[c->n_seen++], sizeof c->seen[0], "%s", id);
        rc = set_value(c->f, section, name, value, why, sizeof why);
    }
    if (rc != 0 && !c->failed) { /* keep the first reason: inih reports the first line */
        c->failed = true;
        snprintf(c->why, sizeof c->why, "%s", why);
    }
    return rc == 0;
}

int scen_file_set(scen_file *f, const char *assignment, char *err, size_t err_len)
{
    char buf[256];
    if (strlen(assignment) >= sizeof buf) {
        snprintf(err, err_len, "--set: assignment too long");
        return -1;
    }
    snprintf(buf, sizeof buf, "%s", assignment);
    char *eq = strchr(buf, '=');
    char *dot = strchr(buf, '.');
    if (!eq || !dot || dot > eq || dot == buf || dot + 1 == eq) {
        snprintf(err, err_len, "--set '%s': expected section.key=value", assignment);
        return -1;
    }
    *eq = '\0';
    *dot = '\0';
    char why[256];
    if (set_value(f, buf, dot + 1, eq + 1, why, sizeof why)) {
        snprintf(err, err_len, "--set '%s': %s", assignment, why);
        return -1;
    }
    return 0;
}

int scen_file_validate(const scen_file *f, char *err, size_t err_len)
{
    char why[200];
    if (host_config_validate(&f->ctrl, why, sizeof why) ||
        scen_validate(&f->world, why, sizeof why)) {
        snprintf(err, err_len, "%s: %s", f->path, why);
        return -1;
    }
    return 0;
}

int scen_file_load(scen_file *f, const char *path, const char *const *sets, uint32_t n_sets,
                   char *err, size_t err_len)
{
    memset(f, 0, sizeof *f);
    host_config_defaults(&f->ctrl);
    scen_defaults(&f->world);
    snprintf(f->path, sizeof f->path, "%s", path);
    static load_ctx ctx; /* 16 kB of seen-keys: not on the stack; loading is not reentrant */
    memset(&ctx, 0, sizeof ctx);
    ctx.f = f;
    const int line = ini_parse(path, on_ini_value, &ctx);
    if (line == -1) {
        snprintf(err, err_len, "%s: cannot open: %s", path, strerror(errno));
        return -1;
    }
    if (line != 0) {
        snprintf(err, err_len, "%s:%d: %s", path, line,
                 ctx.failed ? ctx.why : "syntax error (expected [section] or key = value)");
        return -1;
    }
    for (uint32_t i = 0; i < n_sets; i++) {
        if (scen_file_set(f, sets[i], err, err_len)) return -1;
    }
    return scen_file_validate(f, err, err_len);
}
