/* Rigid-body dynamics terms of the controller's own model: g(q), M(q), the effective mass at a
 * point and its gradient. All work in base coordinates on the poses of kin_data, so they share
 * kin_forward's work. */
#include "host/kin/kin.h"

#include <assert.h>
#include <math.h>
#include <string.h>

#include "common/chol.h"

#include "host/kin/kin_vec.h"

/* Link inertia about its COM rotated into base axes: R I R^T. */
static void kin_inertia_world(const kin_inertial *in, const double R[3][3], double Iw[3][3])
{
    const double *t = in->inertia_kgm2;
    const double I[3][3] = {{t[0], t[3], t[4]}, {t[3], t[1], t[5]}, {t[4], t[5], t[2]}};
    double RI[3][3];
    for (uint32_t r = 0; r < 3u; ++r) {
        for (uint32_t c = 0; c < 3u; ++c) {
            RI[r][c] = R[r][0] * I[0][c] + R[r][1] * I[1][c] + R[r][2] * I[2][c];
        }
    }
    for (uint32_t r = 0; r < 3u; ++r) {
        for (uint32_t c = 0; c < 3u; ++c) {
            Iw[r][c] = RI[r][0] * R[c][0] + RI[r][1] * R[c][1] + RI[r][2] * R[c][2];
        }
    }
}

/* Static RNEA: with qd = qdd = 0 the outward pass is trivial (every link's acceleration is -g
 * relative to a free fall), so only the inward force/moment recursion remains. f is the force
 * link k-1 exerts on link k, n its moment about link k's origin (on joint axis k). */
void kin_gravity(const kin_model *m, const kin_data *d, double g_nm[KIN_NJ])
{
    assert(m != NULL && d != NULL && g_nm != NULL);
    double f[3] = {0.0, 0.0, 0.0}, n[3] = {0.0, 0.0, 0.0};
    for (uint32_t k = KIN_NJ; k >= 1u; --k) {
        /* carry the child's wrench from p_{k+1} to p_k (none beyond link 7) */
        if (k < KIN_NJ) {
            double arm[3], t[3];
            kv_sub(d->pos_m[k + 1u], d->pos_m[k], arm);
            kv_cross(arm, f, t);
            kv_add(n, t, n);
        }
        double fg[3], arm[3], t[3];
        const double mk = m->link[k].mass_kg;
        fg[0] = -mk * m->gravity_m_s2[0];
        fg[1] = -mk * m->gravity_m_s2[1];
        fg[2] = -mk * m->gravity_m_s2[2];
        kv_sub(d->com_m[k], d->pos_m[k], arm);
        kv_cross(arm, fg, t);
        kv_add(n, t, n);
        kv_add(f, fg, f);
        g_nm[k - 1u] = kv_dot(d->axis_w[k - 1u], n);
    }
}

/* CRBA: composite body j = links j..7 (mass mc, COM cc, inertia Ic about cc, base axes).
 * A unit rate of joint j spins composite j about axis z_j through p_j; the momentum rate that
 * needs is F = mc z_j x (cc - p_j) and, about cc, N = Ic z_j. Joint i <= j feels
 * M_ij = z_i . (N + (cc - p_i) x F). */
void kin_mass_matrix(const kin_model *m, const kin_data *d, double mass[KIN_NJ][KIN_NJ])
{
    assert(m != NULL && d != NULL && mass != NULL);
    double mc = 0.0, h[3] = {0.0, 0.0, 0.0}; /* h = sum m c: first mass moment */
    double Io[3][3];                         /* composite inertia about the base origin */
    memset(Io, 0, sizeof Io);

    for (uint32_t k = KIN_NJ; k >= 1u; --k) {
        const kin_inertial *in = &m->link[k];
        const double *c = d->com_m[k];
        double Iw[3][3];
        kin_inertia_world(in, d->rot[k], Iw);
        const double cc2 = kv_dot(c, c);
        for (uint32_t r = 0; r < 3u; ++r) {
            for (uint32_t s = 0; s < 3u; ++s) {
                Io[r][s] += Iw[r][s] + in->mass_kg * ((r == s ? cc2 : 0.0) - c[r] * c[s]);
            }
        }
        mc += in->mass_kg;
        kv_axpy(h, in->mass_kg, c, h);

        /* composite k: COM and inertia about it (parallel-axis theorem backwards) */
        double cc[3], Ic[3][3];
        cc[0] = h[0] / mc;
        cc[1] = h[1] / mc;
        cc[2] = h[2] / mc;
        const double ccn2 = kv_dot(cc, cc);
        for (uint32_t r = 0; r < 3u; ++r) {
            for (uint32_t s = 0; s < 3u; ++s) {
                Ic[r][s] = Io[r][s] - mc * ((r == s ? ccn2 : 0.0) - cc[r] * cc[s]);
            }
        }

        const uint32_t j = k - 1u; /* joint index driving composite k */
        const double *zj = d->axis_w[j];
        double r_j[3], F[3], N[3];
        kv_sub(cc, d->pos_m[k], r_j);
        kv_cross(zj, r_j, F);
        F[0] *= mc;
        F[1] *= mc;
        F[2] *= mc;
        kv_mat_vec(Ic, zj, N);
        for (uint32_t i = 0; i <= j; ++i) {
            double r_i[3], t[3];
            kv_sub(cc, d->pos_m[i + 1u], r_i);
            kv_cross(r_i, F, t);
            kv_add(t, N, t);
            mass[i][j] = kv_dot(d->axis_w[i], t);
            mass[j][i] = mass[i][j];
        }
    }
}

double kin_potential(const kin_model *m, const kin_data *d)
{
    double v = 0.0;
    for (uint32_t k = 1; k < KIN_NLINK; ++k) {
        v -= m->link[k].mass_kg * kv_dot(m->gravity_m_s2, d->com_m[k]);
    }
    return v;
}

void kin_mass_factorize(const kin_model *m, const double mass[KIN_NJ][KIN_NJ], kin_mass_factor *f)
{
    assert(m != NULL && mass != NULL && f != NULL);
    double a[KIN_NJ * KIN_NJ];
    for (uint32_t i = 0; i < KIN_NJ; i++) {
        for (uint32_t j = 0; j < KIN_NJ; j++) a[i * KIN_NJ + j] = mass[i][j];
        a[i * KIN_NJ + i] += m->armature_kgm2[i];
    }
    /* M(q) of our own model is positive definite at every q: a failure is our bug */
    const int ok = chol_factor(KIN_NJ, a, f->l);
    assert(ok);
    (void)ok;
}

/* u = J_c^T s_hat (7 x 1, m/rad); 0 when it is ~0: no joint moves c along s_hat. */
static int kin_jc_t_s(const double jc[3][KIN_NJ], const double s_hat[3], double u[KIN_NJ])
{
    double unorm = 0.0;
    for (uint32_t i = 0; i < KIN_NJ; i++) {
        u[i] = jc[0][i] * s_hat[0] + jc[1][i] * s_hat[1] + jc[2][i] * s_hat[2];
        unorm += u[i] * u[i];
    }
    return unorm > 1e-24;
}

/* phi = u^T A^-1 u (1/kg), x = A^-1 u (rad/s^2 per N along s_hat at c: the joint accelerations
 * a unit push there gives). */
static double kin_phi(const kin_mass_factor *f, const double u[KIN_NJ], double x[KIN_NJ])
{
    chol_solve(KIN_NJ, f->l, u, x);
    double inv = 0.0;
    for (uint32_t i = 0; i < KIN_NJ; i++) inv += u[i] * x[i];
    return inv;
}

double kin_effective_mass_factored(const kin_mass_factor *f, const double jc[3][KIN_NJ],
                                   const double s_hat[3])
{
    assert(f != NULL && jc != NULL && s_hat != NULL);
    double u[KIN_NJ], x[KIN_NJ];
    if (!kin_jc_t_s(jc, s_hat, u)) return INFINITY;
    return 1.0 / kin_phi(f, u, x); /* 1 / (s^T J M^-1 J^T s) */
}

double kin_effective_mass(const kin_model *m, const double mass[KIN_NJ][KIN_NJ],
                          const double jc[3][KIN_NJ], const double s_hat[3])
{
    kin_mass_factor f;
    kin_mass_factorize(m, mass, &f);
    return kin_effective_mass_factored(&f, jc, s_hat);
}

/* A point p fixed on link `link` (1..7) moving with joint rates x (rad/s): its velocity
 * v = sum_{k<link} x_k z_k x (p - p_k) (m/s) and dv[l] = dv/dq_l with x held (m/(s rad)).
 * Joint l turns what lies beyond it. For k > l, z_k and p_k turn with it, which turns the whole
 * term: d(z_k x (p - p_k))/dq_l = z_l x (z_k x (p - p_k)). For k <= l only p moves, by
 * z_l x (p - p_l): z_k x (z_l x (p - p_l)). Summed over k:
 * dv[l] = z_l x (sum_{l<k<link} x_k z_k x (p - p_k)) + w[l] x (z_l x (p - p_l)), with
 * w[l] = sum_{k<=l} x_k z_k (link l+1's angular velocity). Zero for l >= link. */
static void kin_point_vel_dq(const kin_data *d, uint32_t link, const double p[3],
                             const double x[KIN_NJ], const double w[KIN_NJ][3], double v[3],
                             double dv[KIN_NJ][3])
{
    double beyond[3] = {0.0, 0.0, 0.0}; /* sum over k > l, built from the tip down */
    for (uint32_t l = KIN_NJ; l-- > 0;) {
        if (l >= link) {
            memset(dv[l], 0, sizeof dv[l]);
            continue;
        }
        double r[3], col[3], a[3], b[3];
        kv_sub(p, d->pos_m[l + 1u], r);
        kv_cross(d->axis_w[l], r, col); /* J_p column l */
        kv_cross(d->axis_w[l], beyond, a);
        kv_cross(w[l], col, b);
        kv_add(a, b, dv[l]);
        kv_axpy(beyond, x[l], col, beyond);
    }
    memcpy(v, beyond, sizeof beyond);
}

double kin_effective_mass_grad(const kin_model *m, const kin_data *d, const kin_mass_factor *f,
                               uint32_t link, const double c_w[3], const double s_hat[3],
                               double grad_kg_rad[KIN_NJ])
{
    assert(m != NULL && d != NULL && f != NULL && c_w != NULL && s_hat != NULL);
    assert(grad_kg_rad != NULL && link >= 1u && link <= KIN_NJ);
    double jc[3][KIN_NJ], u[KIN_NJ], x[KIN_NJ];
    memset(grad_kg_rad, 0, KIN_NJ * sizeof grad_kg_rad[0]);
    kin_jacp_point(d, link, c_w, jc);
    if (!kin_jc_t_s((const double(*)[KIN_NJ])jc, s_hat, u)) return INFINITY;
    /* A is positive definite, so phi > 0 wherever u is not ~0 */
    const double m_u = 1.0 / kin_phi(f, u, x);

    double w[KIN_NJ][3], acc[3] = {0.0, 0.0, 0.0}; /* w[l]: link l+1's angular velocity */
    for (uint32_t l = 0; l < KIN_NJ; l++) {
        kv_axpy(acc, x[l], d->axis_w[l], acc);
        memcpy(w[l], acc, sizeof acc);
    }

    /* 2 x^T du/dq_l: u^T x = s_hat . v_c, the velocity of c at qd = x */
    double v[3], dv[KIN_NJ][3], dphi[KIN_NJ];
    kin_point_vel_dq(d, link, c_w, x, (const double(*)[3])w, v, dv);
    for (uint32_t l = 0; l < KIN_NJ; l++) dphi[l] = 2.0 * kv_dot(s_hat, dv[l]);

    /* - x^T dM/dq_l x, link by link: d(m_i |v_i|^2) = 2 m_i v_i . dv_i, and with
     * dw_i/dq_l = z_l x (w_i - w[l]), dI_i/dq_l = [z_l]x I_i - I_i [z_l]x (l < i; I_i symmetric):
     * d(w_i^T I_i w_i)/dq_l = 2 (I_i w_i) . (z_l x (w_i - w[l])) - 2 (I_i w_i) . (z_l x w_i)
     *                       = -2 (I_i w_i) . (z_l x w[l]). */
    for (uint32_t i = 1; i < KIN_NLINK; i++) {
        const kin_inertial *in = &m->link[i];
        double Iw[3][3], h[3];
        kin_inertia_world(in, d->rot[i], Iw);
        kv_mat_vec(Iw, w[i - 1u], h);
        kin_point_vel_dq(d, i, d->com_m[i], x, (const double(*)[3])w, v, dv);
        for (uint32_t l = 0; l < i; l++) {
            double zw[3];
            kv_cross(d->axis_w[l], w[l], zw);
            dphi[l] -= 2.0 * (in->mass_kg * kv_dot(v, dv[l]) - kv_dot(h, zw));
        }
    }
    for (uint32_t l = 0; l < KIN_NJ; l++) grad_kg_rad[l] = -m_u * m_u * dphi[l];
    return m_u;
}
