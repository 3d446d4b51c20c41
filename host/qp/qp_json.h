/* qp_json: the JSON-lines problem/result format of qp-solve (and the benchmark), via cJSON.
 *
 *   problem: {"H":[[...]],"f":[...],"A":[[...]],"b":[...],"lb":[...],"ub":[...]}
 *            A/b and lb/ub optional (A and b together); a null entry in lb/ub = unbounded.
 *   result:  {"status":"optimal"|"infeasible"|"max_iter","x":[...],"iterations":N}
 *   error:   {"error":"..."}
 */
#ifndef HOST_QP_QP_JSON_H
#define HOST_QP_QP_JSON_H

#include <stdbool.h>
#include <stddef.h>

#include "host/qp/qp.h"

/* Parses one line into p. On failure returns false and writes a message naming what was
 * wrong into err (err_len bytes). Checks shapes, limits, finiteness and symmetry of H; does
 * not check definiteness (the solver does). */
bool qp_json_parse(const char *line, qp_problem *p, char *err, size_t err_len);

/* Writes the result line (no newline) into out; false if it does not fit. */
bool qp_json_result(const qp_problem *p, const qp_result *r, char *out, size_t out_len);

/* Writes p as a problem line (no newline; infinite bounds as null); false if it does not fit. */
bool qp_json_problem(const qp_problem *p, char *out, size_t out_len);

/* Writes {"error":msg} (no newline) into out; false if it does not fit. */
bool qp_json_error(const char *msg, char *out, size_t out_len);

#endif
