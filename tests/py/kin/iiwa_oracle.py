"""Independent numpy models of the iiwa 7 R800, used as oracles for host/kin (C).

Two kinematic descriptions that must agree with each other and with the C code:
  * dh_*   : the DH table of ../shared/robot/iiwa7.md (all a_i = 0), standard DH, with the joint-4
             sign of docs/CONVENTIONS.md (A4 turns about -y in the link-frame chain);
  * urdf_* : the link-frame chain of docs/CONVENTIONS.md written as 4x4 homogeneous transforms.
Dynamics (gravity torque, mass matrix) are computed here with the textbook Jacobian formulas,
M = sum_k m_k Jv_k^T Jv_k + Jw_k^T R_k I_k R_k^T Jw_k and g = -sum_k Jv_k^T m_k g_vec, a different
route from the C code's RNEA / composite-rigid-body recursion.
"""
from __future__ import annotations

import math

import numpy as np

GRAVITY = np.array([0.0, 0.0, -9.81])

DH_D = [0.34, 0.0, 0.4, 0.0, 0.4, 0.0, 0.126]
DH_ALPHA = [-math.pi / 2, math.pi / 2, -math.pi / 2, math.pi / 2, -math.pi / 2, math.pi / 2, 0.0]
# A4 of the link-frame chain turns about -y while the DH joint 4 turns about +z3 = +y_base at
# q = 0, so the DH angle is -q4 (test_dh_matches_urdf_chain fails with +1 here).
DH_SIGN = [1, 1, 1, -1, 1, 1, 1]

ORIGINS = [(0, 0, 0.1475), (0, -0.0105, 0.1925), (0, 0.0105, 0.2075), (0, 0.0105, 0.1925),
           (0, -0.0105, 0.2075), (0, -0.0707, 0.1925), (0, 0.0707, 0.091)]
FLANGE = (0, 0, 0.035)
AXES = ["z", "y", "z", "-y", "z", "y", "z"]

# mass, com, (ixx, iyy, izz, ixy, ixz, iyz) — docs/CONVENTIONS.md
INERTIALS = [
    (4.855658, (-0.012857, 0, 0.069964), (0.017839, 0.022294, 0.021334, 0, 0.000781, 0)),
    (3.394011, (0, -0.034819, 0.123299), (0.021383, 0.020403, 0.007563, 0, 0, 0.003797)),
    (4.031991, (0, 0.039793, 0.086944), (0.031697, 0.03008, 0.009666, 0, 0, 0.005889)),
    (3.394011, (0, 0.034819, 0.123299), (0.021383, 0.020403, 0.007563, 0, 0, -0.003797)),
    (4.031989, (0, -0.039793, 0.086944), (0.031695, 0.030079, 0.009665, 0, 0, -0.005889)),
    (1.529239, (0, -0.029824, 0.076267), (0.008485, 0.007136, 0.003848, 0, 0, 0.002806)),
    (2.403626, (0, 0.07102, 0.00495), (0.007067, 0.006804, 0.004629, 0, 0, 0.000311)),
    (0.259474, (3e-06, -2e-06, 0.013782), (0.000171, 0.000171, 0.000299, 0, 0, 0)),
]

Q_LIMIT_DEG = [170, 120, 170, 120, 170, 120, 175]


def _rx(a):
    c, s = math.cos(a), math.sin(a)
    return np.array([[1, 0, 0], [0, c, -s], [0, s, c]])


def _ry(a):
    c, s = math.cos(a), math.sin(a)
    return np.array([[c, 0, s], [0, 1, 0], [-s, 0, c]])


def _rz(a):
    c, s = math.cos(a), math.sin(a)
    return np.array([[c, -s, 0], [s, c, 0], [0, 0, 1]])


def _hom(R, p):
    T = np.eye(4)
    T[:3, :3] = R
    T[:3, 3] = p
    return T


def dh_frames(q):
    """Standard DH: T_i = Rz(theta) Tz(d) Rx(alpha). Returns the 8 frames 0..7 (4x4)."""
    T = np.eye(4)
    out = [T.copy()]
    for i in range(7):
        th = DH_SIGN[i] * q[i]
        A = _hom(_rz(th), [0, 0, 0]) @ _hom(np.eye(3), [0, 0, DH_D[i]]) @ _hom(_rx(DH_ALPHA[i]), [0, 0, 0])
        T = T @ A
        out.append(T.copy())
    return out


def dh_flange(q):
    return dh_frames(q)[-1]


def urdf_frames(q):
    """Link-frame chain: [base, link1..link7, flange] as 4x4 transforms in the base frame."""
    rot = {"z": _rz, "y": _ry, "-y": lambda a: _ry(-a)}
    T = np.eye(4)
    out = [T.copy()]
    for i in range(7):
        T = T @ _hom(np.eye(3), ORIGINS[i]) @ _hom(rot[AXES[i]](q[i]), [0, 0, 0])
        out.append(T.copy())
    out.append(T @ _hom(np.eye(3), FLANGE))
    return out


def urdf_axes(frames):
    """World joint axes z_j (7 x 3) and their points (7 x 3)."""
    local = {"z": np.array([0, 0, 1.0]), "y": np.array([0, 1.0, 0]), "-y": np.array([0, -1.0, 0])}
    z = np.array([frames[j + 1][:3, :3] @ local[AXES[j]] for j in range(7)])
    p = np.array([frames[j + 1][:3, 3] for j in range(7)])
    return z, p


def coms(frames):
    return np.array([frames[k][:3, :3] @ np.array(INERTIALS[k][1]) + frames[k][:3, 3] for k in range(8)])


def jac_point(frames, link, p):
    """6 x 7 geometric Jacobian of world point p fixed on link `link` (0..7)."""
    z, pj = urdf_axes(frames)
    J = np.zeros((6, 7))
    for j in range(link):
        J[:3, j] = np.cross(z[j], p - pj[j])
        J[3:, j] = z[j]
    return J


def gravity_torque(q):
    fr = urdf_frames(q)
    c = coms(fr)
    g = np.zeros(7)
    for k in range(1, 8):
        g -= jac_point(fr, k, c[k])[:3].T @ (INERTIALS[k][0] * GRAVITY)
    return g


def potential(q):
    c = coms(urdf_frames(q))
    return -sum(INERTIALS[k][0] * GRAVITY @ c[k] for k in range(1, 8))


def mass_matrix(q):
    fr = urdf_frames(q)
    c = coms(fr)
    M = np.zeros((7, 7))
    for k in range(1, 8):
        m, _, t = INERTIALS[k]
        I = np.array([[t[0], t[3], t[4]], [t[3], t[1], t[5]], [t[4], t[5], t[2]]])
        R = fr[k][:3, :3]
        J = jac_point(fr, k, c[k])
        M += m * J[:3].T @ J[:3] + J[3:].T @ (R @ I @ R.T) @ J[3:]
    return M


def random_q(rng, n):
    lim = np.radians(Q_LIMIT_DEG)
    return rng.uniform(-lim, lim, size=(n, 7))
