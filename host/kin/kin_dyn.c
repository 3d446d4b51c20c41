/* Rigid-body dynamics terms of the controller's own model: g(q) and M(q).
 * Both work in base coordinates on the poses of kin_data, so they share kin_forward's work. */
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
