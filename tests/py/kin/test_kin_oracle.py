"""The numpy oracles agree with each other and with the published facts of the iiwa 7.

These pin the oracle that generates the C tests' golden data (gen_golden.py), so a wrong oracle
cannot silently bless wrong C code."""

import numpy as np
import pytest

import iiwa_oracle as o


def test_flange_at_q0():
    fr = o.urdf_frames(np.zeros(7))
    np.testing.assert_allclose(fr[8][:3, 3], [0, 0, 1.266], atol=1e-12)
    np.testing.assert_allclose(fr[8][:3, :3], np.eye(3), atol=1e-12)
    # joint axes 2, 4, 6 at heights 0.34, 0.74, 1.14 (../shared/robot/iiwa7.md)
    z, p = o.urdf_axes(fr)
    for j, h in ((1, 0.34), (3, 0.74), (5, 1.14)):
        assert p[j][2] == pytest.approx(h, abs=1e-12)


def test_dh_matches_urdf_chain():
    rng = np.random.default_rng(7)
    for q in o.random_q(rng, 200):
        fr = o.urdf_frames(q)
        dh = o.dh_frames(q)
        np.testing.assert_allclose(fr[8], dh[7], atol=1e-12)
        # DH z_{j} (frame j) is joint j+1's axis; the link-frame joint point lies on that line
        z, p = o.urdf_axes(fr)
        for j in range(7):
            zd, pd = dh[j][:3, 2], dh[j][:3, 3]
            assert abs(abs(zd @ z[j]) - 1) < 1e-12
            assert np.linalg.norm(np.cross(zd, p[j] - pd)) < 1e-12


def test_dh_sign_of_joint4_matters():
    q = np.radians([0, 0, 0, 40, 0, 0, 0])
    saved = o.DH_SIGN[3]
    try:
        o.DH_SIGN[3] = 1
        wrong = o.dh_flange(q)[:3, 3]
    finally:
        o.DH_SIGN[3] = saved
    right = o.urdf_frames(q)[8][:3, 3]
    assert np.linalg.norm(wrong - right) > 0.1
    # A4 about -y with q4 > 0: the forearm tips towards -x
    assert right[0] < -0.3


def test_gravity_is_gradient_of_potential():
    rng = np.random.default_rng(3)
    h = 1e-6
    for q in o.random_q(rng, 20):
        num = np.array([(o.potential(q + h * e) - o.potential(q - h * e)) / (2 * h) for e in np.eye(7)])
        np.testing.assert_allclose(o.gravity_torque(q), num, atol=1e-6)


def test_mass_matrix_spd_and_kinetic_energy():
    rng = np.random.default_rng(4)
    for q in o.random_q(rng, 20):
        M = o.mass_matrix(q)
        np.testing.assert_allclose(M, M.T, atol=1e-14)
        assert np.linalg.eigvalsh(M).min() > 1e-4
    # KUKA states about 23.9 kg for the whole arm, base included
    total = sum(m for m, _, _ in o.INERTIALS)
    assert 22 < total < 25


def test_mass_matrix_matches_kinetic_energy_of_finite_motion():
    # 1/2 qd^T M qd equals the kinetic energy from finite-difference link velocities
    rng = np.random.default_rng(5)
    q = o.random_q(rng, 1)[0]
    qd = rng.normal(size=7)
    h = 1e-6
    f0, f1 = o.urdf_frames(q - h * qd), o.urdf_frames(q + h * qd)
    c0, c1 = o.coms(f0), o.coms(f1)
    ke = 0.0
    for k in range(1, 8):
        m, _, t = o.INERTIALS[k]
        v = (c1[k] - c0[k]) / (2 * h)
        dR = (f1[k][:3, :3] - f0[k][:3, :3]) / (2 * h)
        R = o.urdf_frames(q)[k][:3, :3]
        W = dR @ R.T
        w = np.array([W[2, 1], W[0, 2], W[1, 0]])
        I = np.array([[t[0], t[3], t[4]], [t[3], t[1], t[5]], [t[4], t[5], t[2]]])
        ke += 0.5 * m * v @ v + 0.5 * w @ (R @ I @ R.T) @ w
    assert 0.5 * qd @ o.mass_matrix(q) @ qd == pytest.approx(ke, rel=1e-6)


def test_known_pose_elbow_bent():
    # q2 = 90 deg: the arm above A2 lies along +x at height 0.34 (A2 turns about +y: z -> +x)
    q = np.radians([0, 90, 0, 0, 0, 0, 0])
    p = o.urdf_frames(q)[8][:3, 3]
    np.testing.assert_allclose(p, [1.266 - 0.34, 0, 0.34], atol=1e-12)
    # holding torque of A2 = -(sum over links 2..7 of m g x_com): tipping further lowers the arm
    c = o.coms(o.urdf_frames(q))
    expect = -9.81 * sum(o.INERTIALS[k][0] * c[k][0] for k in range(2, 8))
    assert expect < -50
    assert o.gravity_torque(q)[1] == pytest.approx(expect, rel=1e-12)
    assert o.gravity_torque(q)[0] == pytest.approx(0, abs=1e-9)
