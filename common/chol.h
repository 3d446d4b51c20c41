/* Cholesky factorisation and solve of a small symmetric positive definite matrix (row-major,
 * n x n, n given by the caller): M(q) of the robot and its congruences. No heap; O(n^3) and
 * O(n^2) bounded loops. */
#ifndef COMMON_CHOL_H
#define COMMON_CHOL_H

#include <stdint.h>

/* L (lower triangular, zeros above) with A = L L^T. 1; 0 when A is not (numerically) positive
 * definite: a pivot not above 1e-12 times its diagonal entry, or not positive. */
int chol_factor(uint32_t n, const double *a, double *l);

/* x = A^-1 b from the factor of chol_factor (x may alias b). */
void chol_solve(uint32_t n, const double *l, const double *b, double *x);

#endif
