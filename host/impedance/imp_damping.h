/* Joint damping D from a damping ratio zeta, the stiffness K (diagonal) and the joint-space mass
 * matrix M(q), so that the heavy proximal joints get more damping than the light wrist joints
 * (a D from K alone would under-damp the shoulder and over-damp the wrist).
 *
 *  IMP_DAMP_DIAG   per joint: D = diag(2 zeta sqrt(K_i M_ii)); off-diagonal coupling of M ignored.
 *  IMP_DAMP_MODAL  double diagonalisation (Albu-Schaeffer et al. 2003): find Q with M = Q^T Q and
 *                  K = Q^T diag(lambda) Q, then D = Q^T diag(2 zeta sqrt(lambda_i)) Q, so every
 *                  mode of the linearised closed loop M qdd + D qd + K q = 0 has damping
 *                  ratio zeta.
 *                  Computed as M = L L^T (Cholesky), A = L^-1 K L^-T = V diag(lambda) V^T (cyclic
 *                  Jacobi, bounded sweeps), D = 2 zeta L V diag(sqrt lambda) V^T L^T.
 *
 * Both give a symmetric positive semi-definite D, which is all the energy tank needs
 * (qdot^T D qdot >= 0). No heap; all scratch lives in imp_damp_ws.
 */
#ifndef HOST_IMPEDANCE_IMP_DAMPING_H
#define HOST_IMPEDANCE_IMP_DAMPING_H

#include "host/impedance/imp_defs.h"

typedef enum {
    IMP_DAMP_DIAG = 0,
    IMP_DAMP_MODAL = 1,
} imp_damp_method;

/* Cyclic Jacobi sweeps allowed; a 7 x 7 symmetric matrix converges in 2..7 from cold (5
 * typically), in 2..3 warm-started from the previous cycle's eigenvectors. */
#define IMP_DAMP_MAX_SWEEPS 12
/* Warm-started calls between re-orthonormalisations of the carried eigenvectors. */
#define IMP_DAMP_REORTHO_EVERY 32u

typedef struct {
    double l[IMP_NJ * IMP_NJ]; /* Cholesky factor of M, lower, row-major (7 x 7) */
    double a[IMP_NJ * IMP_NJ]; /* L^-1 K L^-T, diagonalised in place (7 x 7) */
    double v[IMP_NJ * IMP_NJ]; /* eigenvectors of a, columns (7 x 7) */
    double w[IMP_NJ * IMP_NJ]; /* L V diag(lambda^1/4) (7 x 7) */
    uint32_t sweeps;           /* sweeps used by the last MODAL call */
    uint8_t have_v;            /* v holds the last call's eigenvectors: the warm start */
    uint32_t warm_calls;       /* warm-started calls, for the periodic re-orthonormalisation */
} imp_damp_ws;

typedef enum {
    IMP_DAMP_OK = 0,
    IMP_DAMP_FELL_BACK = 1, /* M not positive definite for Cholesky: DIAG used instead */
} imp_damp_status;

/* Empties the workspace: the next MODAL call starts cold. */
void imp_damp_ws_init(imp_damp_ws *ws);
/* d_nms_rad (7 x 7, row-major) from k_nm_rad (7, all >= 0) and m_kgm2 (7 x 7, row-major,
 * symmetric, positive diagonal). ws (from imp_damp_ws_init) carries the eigenvectors from
 * call to call as the warm start of the next MODAL call. */
imp_damp_status imp_damping(imp_damp_method method, double zeta, const double k_nm_rad[IMP_NJ],
                            const double m_kgm2[IMP_NJ * IMP_NJ], double d_nms_rad[IMP_NJ * IMP_NJ],
                            imp_damp_ws *ws);

#endif
