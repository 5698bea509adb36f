"""The equations of Zhao, Wang and Guo, "Coordinated dynamics control of a free-floating dual-arm space robot", planar.

One numbered equation, one pure function on arrays. The paper is 3-D; here
every twist is planar, (vx, vy, omega) in I, and every wrench is (fx, fy, mz)
in I with the moment about the point whose velocity the twist gives. Sizes:
nr = 3 + 2N robot coordinates (base x, y, theta | arm 1 | arm 2), 2N joints,
6 = two hands x 3. The rigid-body terms (mass matrices, bias forces, hand
Jacobians, momentum matrix and their rates) come from Pinocchio
(`components.control.nominal`); nothing here is hand-derived dynamics.

The OCR text of the paper is garbled in several places; where it is, the
equation was derived again from the physics, and the docstring says so.
"""
from typing import NamedTuple

import numpy as np
from scipy.linalg import lapack

NB = 3   # planar floating-base coordinates (x, y, theta)
_EYE6 = np.identity(6)   # E_6 of eq. (14), made once
_EYE6.flags.writeable = False


def solve(a, b):
    """a^-1 b for a small square `a` (LAPACK dgesv; numpy.linalg.solve costs 4 times more on 3x3)."""
    _, _, x, info = lapack.dgesv(a, b)
    if info != 0:
        raise np.linalg.LinAlgError(f"singular matrix in solve (dgesv info = {info})")
    return x


def inverse_and_condition(a):
    """Inverse (pseudo-inverse if wide or tall) and 2-norm condition number of `a` (LAPACK).

    Returns (a^+ : (n, m), condition number, inf when rank-deficient). A square `a` (J_e of
    two 3-link arms) is inverted by LU (dgesv) and its condition number taken from its singular
    values alone (dgesvd without vectors): 5 us against 13 us for the full SVD, which the
    pseudo-inverse of a non-square `a` needs.
    """
    rows, cols = a.shape
    if rows == cols:
        s = _singular_values(a)
        _, _, inverse, info = lapack.dgesv(a, np.identity(rows))
        if s[-1] > 0 and info == 0:   # else singular to working precision: the SVD's pseudo-inverse
            return inverse, float(s[0] / s[-1])
    u, s, vt, info = lapack.dgesdd(a, full_matrices=0)
    if info != 0:
        raise np.linalg.LinAlgError(f"SVD did not converge (dgesdd info = {info})")
    condition = float(s[0] / s[-1]) if s[-1] > 0 else float("inf")
    return (vt.T / np.where(s > 0, s, np.inf)) @ u.T, condition


def _singular_values(a):
    """Singular values of `a`, largest first (LAPACK dgesvd without the vectors)."""
    _, s, _, info = lapack.dgesvd(a, compute_uv=0)
    if info != 0:
        raise np.linalg.LinAlgError(f"SVD did not converge (dgesvd info = {info})")
    return s


def hand_to_object_map(r):
    """J_ce^-1 of each hand: object twist from a hand's twist, 1/2 [J_ce1^-1, J_ce2^-1], Zhao et al. eq. (9).

    r : (2, 2) grip points minus the object centroid, in I.
    Returns J_c : (3, 6), the average of the object twists the two hands imply
    (v_c = v_ei - omega x r_i); exact on the closed chain, where both agree.
    """
    (x1, y1), (x2, y2) = r.tolist()   # one array from floats: 10 times cheaper than filling blocks
    return 0.5 * np.array([[1.0, 0.0, y1, 1.0, 0.0, y2], [0.0, 1.0, -x1, 0.0, 1.0, -x2], [0.0, 0.0, 1.0, 0.0, 0.0, 1.0]])


def hand_to_object_map_rate(r, omega_c, X_e_dot):
    """J_c-dot X_e-dot of `hand_to_object_map`, exact: r_i rotates with the object, r_i' = omega_c x r_i (eq. (9)).

    r : (2, 2); omega_c : object angular rate; X_e_dot : (6,) hand twists.
    Returns (3,).
    """
    (x1, y1), (x2, y2) = r.tolist()
    w1, w2 = 0.5 * omega_c * X_e_dot[2], 0.5 * omega_c * X_e_dot[5]
    # d(ry)/dt = omega_c rx and -d(rx)/dt = omega_c ry, times each hand's angular rate
    return np.array([w1 * x1 + w2 * x2, w1 * y1 + w2 * y2, 0.0])


def held_momentum_map(P, J_h, J_c):
    """G = P_r + P_c J_c J_h: total momentum of robot and held object per robot velocity v_r, Zhao et al. eq. (9).

    P : (3, nr + 3) as in `base_velocity_map`; J_h : (6, nr); J_c : (3, 6). Returns G : (3, nr),
    with G v_r = 0 on the closed chain (V_c = J_c J_h v_r). Its first 3 columns are the
    P_b + P_c J_c J_b that `base_velocity_map` and `generalized_jacobian_rate` invert.
    """
    nr = J_h.shape[1]
    return P[:, :nr] + (P[:, nr:] @ J_c) @ J_h


def base_velocity_map(P, J_h, J_c, G=None):
    """J_s of V_0 = J_s q-dot, Zhao et al. eq. (9): zero total momentum of base, arms and the held object.

    P : (3, nr + 3) total momentum (px, py, L about the origin of I) per generalized
        velocity of robot and object; J_h : (6, nr) hand Jacobians [J_b, J_q]; J_c : (3, 6);
    G : (3, nr) `held_momentum_map(P, J_h, J_c)`, if already computed.
    Returns J_s : (3, 2N).

    Re-derived (the OCR loses the matrix names): with V_c = J_c (J_b V_0 + J_q q-dot),
    P_b V_0 + P_m q-dot + P_c V_c = 0 gives J_s = -(P_b + P_c J_c J_b)^-1 (P_m + P_c J_c J_q),
    the paper's -(M0 + Mm S D + Mc J_cb)^-1 (Mm S Phi N + Mc J_cq) with P from Pinocchio.
    """
    G = held_momentum_map(P, J_h, J_c) if G is None else G
    return -solve(G[:, :NB], G[:, NB:])


def generalized_jacobian(J_h, J_s):
    """Generalized Jacobian J_e = J_b J_s + J_q of X_e-dot = J_e q-dot, Zhao et al. eqs. (10)-(11).

    J_h : (6, nr) hand Jacobians [J_b, J_q]; J_s : (3, 2N). Returns J_e : (6, 2N).
    """
    return J_h[:, :NB] @ J_s + J_h[:, NB:]


def generalized_jacobian_rate(P, P_dot_v, J_h, J_h_dot_v, J_c, J_c_dot_X_e, G=None):
    """J_e-dot q-dot, the time derivative of eqs. (9)-(11) along the motion at q-ddot = 0 (exact, no differencing).

    P : (3, nr + 3) momentum matrix; P_dot_v : (3,) its rate times v (momentum rate at zero
    acceleration); J_h : (6, nr); J_h_dot_v : (6,) hand classical accelerations at zero
    acceleration; J_c : (3, 6); J_c_dot_X_e : (3,) from `hand_to_object_map_rate`;
    G : (3, nr) `held_momentum_map(P, J_h, J_c)`, if already computed.
    Returns (6,).

    Not in the paper (it gives no expression). Differentiating the momentum identity
    P v = 0 with V_c = J_c X_e-dot and X_e-dot = J_h v_r at q-ddot = 0:
    (P_b + P_c J_c J_b) V_0-dot = -(P-dot v + P_c (J_c-dot X_e-dot + J_c J_h-dot v_r)),
    then J_e-dot q-dot = J_b V_0-dot + J_h-dot v_r.
    """
    nr = J_h.shape[1]
    G = held_momentum_map(P, J_h, J_c) if G is None else G
    V_0_dot = -solve(G[:, :NB], P_dot_v + P[:, nr:] @ (J_c_dot_X_e + J_c @ J_h_dot_v))
    return J_h[:, :NB] @ V_0_dot + J_h_dot_v


class ReducedDynamics(NamedTuple):
    """M q-ddot + C = tau - J^T F of Zhao et al. eq. (12): M (2N, 2N), C (2N,), J (6, 2N)."""
    M: np.ndarray
    C: np.ndarray
    J: np.ndarray


def reduced_dynamics(H, n, J_h):
    """Joint-space dynamics of the free-floating robot with the base eliminated, Zhao et al. eq. (12).

    H : (nr, nr) robot mass matrix; n : (nr,) robot bias forces (Coriolis, centrifugal);
    J_h : (6, nr) hand Jacobians. F : (6,) wrenches the hands apply to the object.
    Returns ReducedDynamics(M, C, J).

    Re-derived (the OCR drops tau and garbles M, C): the base rows H_b V_0-dot + H_bm q-ddot
    + n_b = -J_b^T F give V_0-dot; substituting in the joint rows yields
    M = H_m - H_bm^T H_b^-1 H_bm, C = n_m - H_bm^T H_b^-1 n_b, J = J_q - J_b H_b^-1 H_bm.
    """
    H_bm = H[:NB, NB:]
    Hn = np.concatenate((H, n[:, None]), axis=1)        # [H, n]: one solve and one product give M and C
    coupling = solve(H[:NB, :NB], Hn[:NB, NB:])         # H_b^-1 [H_bm, n_b]
    MC = Hn[NB:, NB:] - H_bm.T @ coupling               # [M, C]
    M, C = MC[:, :-1], MC[:, -1]
    J = J_h[:, NB:] - J_h[:, :NB] @ coupling[:, :-1]
    return ReducedDynamics(M, C, J)


def object_wrench(J_ce, F):
    """Resultant wrench on the object, F_0 = J_ce^T F = M_c X_c-ddot + C_c, Zhao et al. eq. (13).

    J_ce : (6, 3); F : (6,) hand wrenches about the grip points. Returns F_0 : (3,) about the centroid.
    """
    return J_ce.T @ F


def force_decomposition(J_ce):
    """(J_ce^T)^+ and the internal-force projector of F = F_m + F_I, Zhao et al. eq. (14).

    J_ce : (6, 3). Returns ((J_ce^T)^+ = J_ce (J_ce^T J_ce)^-1 : (6, 3),
    P_N = E_6 - (J_ce^T)^+ J_ce^T : (6, 6)); F_I = P_N F, J_ce^T F_I = 0.
    """
    pseudo_inverse = solve(J_ce.T @ J_ce, J_ce.T).T      # J_ce (J_ce^T J_ce)^-1, the Gram matrix being symmetric
    return pseudo_inverse, _EYE6 - pseudo_inverse @ J_ce.T


def grasp_matrix(r):
    """J_ce of the closed-chain relation J_e q-dot = J_ce X_c-dot, Zhao et al. eq. (15).

    r : (2, 2) grip points minus the object centroid, in I. Returns J_ce : (6, 3),
    each hand's twist v_ei = v_c + omega_c x r_i, omega_ei = omega_c.
    """
    (x1, y1), (x2, y2) = r.tolist()
    return np.array([[1.0, 0.0, -y1], [0.0, 1.0, x1], [0.0, 0.0, 1.0], [1.0, 0.0, -y2], [0.0, 1.0, x2], [0.0, 0.0, 1.0]])


def grasp_matrix_rate(r, omega_c):
    """J_ce-dot X_c-dot of eq. (16), exact: the centripetal acceleration -omega_c^2 r_i of each grip point.

    r : (2, 2); omega_c : object angular rate. Returns (6,).
    """
    (x1, y1), (x2, y2) = r.tolist()
    w2 = omega_c * omega_c
    return np.array([-w2 * x1, -w2 * y1, 0.0, -w2 * x2, -w2 * y2, 0.0])


def joint_acceleration(J_e_inv, J_ce, X_c_ddot, b_chain):
    """q-ddot = J_e^-1 (J_ce X_c-ddot + J_ce-dot X_c-dot - J_e-dot q-dot), Zhao et al. eq. (16).

    J_e_inv : (2N, 6) inverse (pseudo-inverse if 2N > 6) of J_e; J_ce : (6, 3);
    X_c_ddot : (3,); b_chain : (6,) = J_ce-dot X_c-dot - J_e-dot q-dot. Returns (2N,).
    """
    return J_e_inv @ (J_ce @ X_c_ddot + b_chain)


class ObjectDynamics(NamedTuple):
    """M_c X_c-ddot + C_c = F_0 of Zhao et al. eq. (13): M_c (3, 3), C_c (3,) (zero in the plane: omega x I omega = 0)."""
    M_c: np.ndarray
    C_c: np.ndarray


def combined_dynamics(reduced, J_e_inv, J_ce, J_ce_T_pinv, obj, b_chain):
    """A_c, B_c of tau = A_c X_c-ddot + B_c + J^T F_I, Zhao et al. eq. (17).

    reduced : ReducedDynamics of eq. (12); J_e_inv : (2N, 6); J_ce : (6, 3); J_ce_T_pinv : (6, 3)
    (J_ce^T)^+ of eq. (14); obj : ObjectDynamics of eq. (13); b_chain : (6,) as in eq. (16).
    Returns A_c : (2N, 3), B_c : (2N,).

    Re-derived (the OCR prints A_c X_c + B_c = -J^T F_I without tau): eqs. (14) and (16)
    in (12) give A_c = M J_e^-1 J_ce + J^T (J_ce^T)^+ M_c and
    B_c = M J_e^-1 b_chain + C + J^T (J_ce^T)^+ C_c.
    """
    M, C, J = reduced
    JT_pinv = J.T @ J_ce_T_pinv
    M_Je_inv = M @ J_e_inv
    return M_Je_inv @ J_ce + JT_pinv @ obj.M_c, M_Je_inv @ b_chain + C + JT_pinv @ obj.C_c


def servo_acceleration(X_d, V_d, A_d, X, V, gains):
    """Commanded object acceleration, the bracket of Zhao et al.'s position law (19) (error dynamics (22)).

    X_d, V_d, A_d : (3,) desired object pose, twist, acceleration in I; X, V : (3,) measured;
    gains : (K_p, K_v) scalars (the paper's K_p E_3, K_v E_3). Returns (3,).
    """
    K_p, K_v = gains
    return A_d + K_v * (V_d - V) + K_p * (X_d - X)


def position_torque(A_c, B_c, X_c_ddot_cmd):
    """Object-position torque tau_p = A_c (X_d-ddot + K_v e-dot + K_p e) + B_c, Zhao et al. eq. (19).

    A_c : (2N, 3); B_c : (2N,); X_c_ddot_cmd : (3,) from `servo_acceleration`. Returns (2N,).
    """
    return A_c @ X_c_ddot_cmd + B_c


def internal_force_torque(J, P_N, F_I_d, K_i, z):
    """Internal-force torque tau_i = J^T P_N (F_I^d + K_i z), z = integral of (F_I^d - F_I) dt, Zhao et al. eq. (20).

    J : (6, 2N) force Jacobian of eq. (12); P_N : (6, 6) projector of eq. (14);
    F_I_d : (6,); K_i : scalar; z : (6,) integral state. Returns (2N,).

    The projection P_N is added: the error analysis (21)-(22) needs J_ce^T e_f = 0, which
    holds only for null-space vectors, and the null space turns with the object while
    z integrates; projected, tau_i adds a wrench with J_ce^T of it exactly zero.
    """
    return J.T @ (P_N @ (F_I_d + K_i * z))


def internal_force_error(F_I_d, P_N, F):
    """Integrand e_f = F_I^d - F_I of eq. (20), with F_I = P_N F the internal part of the measured wrenches (14).

    F_I_d : (6,); P_N : (6, 6); F : (6,) measured hand wrenches. Returns (6,).
    """
    return F_I_d - P_N @ F
