/* Cholesky factorisation and solve (see chol.h). */
#include "common/chol.h"

#include <math.h>
#include <string.h>

#define AT(a, i, j) (a)[(size_t)(i)*n + (j)]

int chol_factor(uint32_t n, const double *a, double *l)
{
    memset(l, 0, sizeof(double) * n * n);
    for (uint32_t j = 0; j < n; ++j) {
        double s = AT(a, j, j);
        for (uint32_t p = 0; p < j; ++p) s -= AT(l, j, p) * AT(l, j, p);
        if (!(s > 1e-12 * AT(a, j, j)) || !(s > 0.0)) return 0;
        double ljj = sqrt(s);
        AT(l, j, j) = ljj;
        for (uint32_t i = j + 1; i < n; ++i) {
            double t = AT(a, i, j);
            for (uint32_t p = 0; p < j; ++p) t -= AT(l, i, p) * AT(l, j, p);
            AT(l, i, j) = t / ljj;
        }
    }
    return 1;
}

void chol_solve(uint32_t n, const double *l, const double *b, double *x)
{
    for (uint32_t i = 0; i < n; ++i) { /* L y = b */
        double t = b[i];
        for (uint32_t p = 0; p < i; ++p) t -= AT(l, i, p) * x[p];
        x[i] = t / AT(l, i, i);
    }
    for (uint32_t i = n; i-- > 0;) { /* L^T x = y */
        double t = x[i];
        for (uint32_t p = i + 1; p < n; ++p) t -= AT(l, p, i) * x[p];
        x[i] = t / AT(l, i, i);
    }
}
