/* qp-solve: solves one QP per input line (JSON, see host/qp/qp_json.h) and prints one
 * result line per input line. A malformed line prints {"error":"..."} naming the problem and
 * the tool goes on; the exit status is 1 if any line was malformed, 2 on bad usage.
 *
 *   qp-solve [--warm] [--max-iter N] [FILE]      (no FILE: standard input)
 *
 * --warm starts each solve from the previous line's active set (when the sizes match), as
 * the controller does from cycle to cycle; by default every line is solved cold.
 */
#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "host/qp/qp.h"
#include "host/qp/qp_json.h"

static void usage(FILE *to)
{
    fprintf(to, "usage: qp-solve [--warm] [--max-iter N] [FILE]\n"
                "  reads one JSON problem per line: {\"H\":[[...]],\"f\":[...],\"A\":[[...]],"
                "\"b\":[...],\"lb\":[...],\"ub\":[...]}\n");
}

int main(int argc, char **argv)
{
    qp_settings set;
    qp_settings_default(&set);
    set.warm_start = false;
    const char *path = NULL;
    for (int i = 1; i < argc; ++i) {
        if (!strcmp(argv[i], "--warm")) {
            set.warm_start = true;
        } else if (!strcmp(argv[i], "--max-iter")) {
            char *end = NULL;
            long v = (i + 1 < argc) ? strtol(argv[i + 1], &end, 10) : -1;
            if (i + 1 >= argc || *end != '\0' || v < 1 || v > 100000) {
                fprintf(stderr, "qp-solve: --max-iter wants an integer 1..100000\n");
                return 2;
            }
            set.max_iter = (int32_t)v;
            ++i;
        } else if (!strcmp(argv[i], "-h") || !strcmp(argv[i], "--help")) {
            usage(stdout);
            return 0;
        } else if (argv[i][0] == '-' && argv[i][1] != '\0') {
            fprintf(stderr, "qp-solve: unknown option '%s'\n", argv[i]);
            usage(stderr);
            return 2;
        } else if (!path) {
            path = argv[i];
        } else {
            fprintf(stderr, "qp-solve: more than one input file given\n");
            return 2;
        }
    }
    FILE *in = stdin;
    if (path && strcmp(path, "-")) {
        in = fopen(path, "r");
        if (!in) {
            fprintf(stderr, "qp-solve: cannot open '%s': %s\n", path, strerror(errno));
            return 2;
        }
    }
    static qp_problem prob;
    static qp_workspace work;
    static qp_result res;
    static char out[65536];
    char err[256];
    qp_workspace_init(&work);
    char *line = NULL;
    size_t cap = 0;
    ssize_t got;
    long lineno = 0, n_bad = 0;
    while ((got = getline(&line, &cap, in)) != -1) {
        ++lineno;
        while (got > 0 && (line[got - 1] == '\n' || line[got - 1] == '\r')) line[--got] = '\0';
        /* a blank line still gets its answer, so output line k always answers input line k */
        bool ok = false;
        if (strspn(line, " \t") == (size_t)got)
            snprintf(err, sizeof err, "empty line");
        else
            ok = qp_json_parse(line, &prob, err, sizeof err);
        if (ok) {
            qp_status st = qp_solve(&prob, &set, &work, &res);
            if (st == QP_NOT_CONVEX) {
                snprintf(err, sizeof err, "H is not positive definite");
                ok = false;
            } else if (st == QP_INVALID) {
                snprintf(err, sizeof err, "problem data out of range");
                ok = false;
            }
        }
        if (ok) {
            if (!qp_json_result(&prob, &res, out, sizeof out)) {
                fprintf(stderr, "qp-solve: line %ld: result does not fit the output buffer\n",
                        lineno);
                return 2;
            }
        } else {
            ++n_bad;
            fprintf(stderr, "qp-solve: line %ld: %s\n", lineno, err);
            if (!qp_json_error(err, out, sizeof out)) return 2;
        }
        fputs(out, stdout);
        fputc('\n', stdout);
        fflush(stdout);
    }
    free(line);
    if (in != stdin) fclose(in);
    return n_bad ? 1 : 0;
}
