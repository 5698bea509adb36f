"""The equations of Zhao, Wang and Guo, "Coordinated dynamics control of a free-floating dual-arm space robot", in 3D.

The paper states its law in 3D (6D twists and wrenches, a 12 x 12 J_e) and
tests it in the plane; `components.control.zhao` is the planar form. Here every
twist is X = (v, omega) in I, v of the point the twist is taken at, and every
wrench F = (f, m) in I with the moment about that point (the plant's `wrench*`
outputs: about the weld point). Sizes: nr = 6 + n robot velocities (Pinocchio's
free-flyer base velocity, in the base joint frame, then the n joint rates of arm
1 and arm 2), 12 = two hands x 6, the object's 6. The rigid-body terms (mass
matrix, bias forces, hand Jacobians and their drift) come from Pinocchio
(`components.control3d.nominal`); the object's are Newton-Euler, eq. (13).

Eqs. (16)-(20) are the same algebra in any dimension and are used from the
planar module: `joint_acceleration` (16), `combined_dynamics` (17),
`position_torque` (19), `internal_force_torque` and `internal_force_error` (20).
What differs in 3D is here: the generalized Jacobian and its rate with six
momentum components (9)-(11), the reduced dynamics with a 6-coordinate base
(12), the object's gyroscopic term (13), the 12 x 6 grasp matrix and its rate
(15)-(16), the 12-dimensional force decomposition (14) and the attitude error
of the servo law (19). Where the OCR of the paper is garbled, the planar module
says what was derived again; the 3D forms follow the same derivations.
"""
import numpy as np
import pinocchio as pin
from scipy.linalg import lapack

from components.control.zhao import ReducedDynamics, solve

NB = 6   # free-flyer base velocity coordinates (linear, angular, in the base joint frame)
_E3 = np.eye(3)
_E12 = np.eye(12)
_STACKED_E6 = np.vstack((np.eye(6), np.eye(6)))   # (12, 6): the identity blocks of J_ce (and of J_c, transposed)
_HALF_STACKED_E6 = 0.5 * _STACKED_E6.T


def hand_to_object_map(r):
    """J_c = 1/2 [J_ce1^-1, J_ce2^-1] of eq. (9): the object twist the hand twists imply, averaged.

    r : (2, 3) weld points minus the object centroid, in I. Returns J_c : (6, 12), with
    J_cei^-1 = [[E, [r_i]x], [0, E]]: v_c = v_ei - omega_ei x r_i, omega_c = omega_ei
    (exact on the closed chain, where both hands agree).
    """
    J_c = _HALF_STACKED_E6.copy()
    J_c[:3, 3:6], J_c[:3, 9:12] = 0.5 * pin.skew(r[0]), 0.5 * pin.skew(r[1])
    return J_c


def hand_to_object_map_rate(r, omega_c, X_e_dot):
    """J_c-dot X_e-dot of `hand_to_object_map`, exact: r_i rotates with the object, r_i' = omega_c x r_i.

    r : (2, 3); omega_c : (3,) object angular velocity in I; X_e_dot : (12,) hand twists. Returns (6,).
    """
    w = pin.skew(omega_c)
    linear = pin.skew(w @ r[0]) @ X_e_dot[3:6] + pin.skew(w @ r[1]) @ X_e_dot[9:12]
    return np.concatenate((0.5 * linear, np.zeros(3)))


def momentum_shift(c):
    """X*_c = [[E, 0], [[c]x, E]]: a momentum (p, L about c) as (p, L about the origin of I), L_O = L_c + c x p. (6, 6)"""
    shift = np.eye(6)
    shift[3:, :3] = pin.skew(c)
    return shift


class ObjectDynamics3D:
    """M_c X_c-ddot + C_c = F_0 of Zhao et al. eq. (13), in I about the centroid.

    M_c = diag(m E3, I_c) with I_c = R I_body R^T the inertia in I; C_c = (0, omega x I_c omega),
    the gyroscopic term (zero in the plane). Attributes M_c : (6, 6), C_c : (6,).
    """

    def __init__(self, mass, inertia_body, rotation, omega):
        inertia = rotation @ inertia_body @ rotation.T
        self.M_c = np.zeros((6, 6))
        self.M_c[:3, :3] = mass * _E3
        self.M_c[3:, 3:] = inertia
        self.C_c = np.concatenate((np.zeros(3), pin.skew(omega) @ (inertia @ omega)))


def held_momentum_map(P_r, P_c, J_h, J_c):
    """G = P_r + P_c J_c J_h: total momentum (about the origin of I) of robot and held object per robot velocity, eq. (9).

    P_r : (6, nr) robot momentum per robot velocity; P_c : (6, 6) object momentum per object twist
    (X*_c M_c); J_h : (12, nr) hand Jacobians; J_c : (6, 12). Returns G : (6, nr); G v_r = 0 on the
    closed chain with zero momentum, and G[:, :6] is the P_b + P_c J_c J_b eqs. (9) and (11) invert.
    """
    return P_r + (P_c @ J_c) @ J_h


def base_velocity_map(G):
    """J_s of V_0 = J_s q-dot, Zhao et al. eq. (9): zero total momentum of base, arms and the held object.

    G : (6, nr) from `held_momentum_map`. Returns J_s : (6, n).
    With V_c = J_c (J_b V_0 + J_q q-dot), P_b V_0 + P_m q-dot + P_c V_c = 0 gives
    J_s = -(P_b + P_c J_c J_b)^-1 (P_m + P_c J_c J_q) (the planar module derives it again from the paper's).
    """
    return -solve(G[:, :NB], G[:, NB:])


def generalized_jacobian(J_h, J_s):
    """Generalized Jacobian J_e = J_b J_s + J_q of X_e-dot = J_e q-dot, Zhao et al. eqs. (10)-(11).

    J_h : (12, nr) hand Jacobians [J_b, J_q]; J_s : (6, n). Returns J_e : (12, n).
    """
    return J_h[:, :NB] @ J_s + J_h[:, NB:]


def generalized_jacobian_rate(G, P_c, momentum_drift, J_h, J_h_dot_v, J_c, J_c_dot_X_e):
    """J_e-dot q-dot: the hand accelerations of eqs. (9)-(11) at q-ddot = 0 (exact, no differencing).

    G : (6, nr) `held_momentum_map`; P_c : (6, 6); momentum_drift : (6,) rate of the total momentum at
    zero robot acceleration and zero object acceleration (robot: Pinocchio's bias forces on the base,
    object: X*_c C_c); J_h : (12, nr); J_h_dot_v : (12,) hand classical accelerations at zero
    acceleration; J_c : (6, 12); J_c_dot_X_e : (6,) `hand_to_object_map_rate`. Returns (12,).

    Not in the paper. The total momentum stays zero: with q-ddot = 0 and the object following the
    hands (X_c-ddot = J_c X_e-ddot + J_c-dot X_e-dot), (P_b + P_c J_c J_b) V_0-dot =
    -(momentum_drift + P_c (J_c J_h-dot v_r + J_c-dot X_e-dot)), then J_e-dot q-dot = J_b V_0-dot + J_h-dot v_r.
    """
    V_0_dot = -solve(G[:, :NB], momentum_drift + P_c @ (J_c_dot_X_e + J_c @ J_h_dot_v))
    return J_h[:, :NB] @ V_0_dot + J_h_dot_v


def pseudo_inverse_and_condition(J_e):
    """J_e^+ and the 2-norm condition number of a full-rank J_e (12 x n), from its Gram matrix (eq. 16's J_e^-1).

    Wide (n >= 12, redundant arms): J_e^+ = J_e^T (J_e J_e^T)^-1; tall (n < 12, e.g. the planar robot,
    whose hands cannot leave the plane): (J_e^T J_e)^-1 J_e^T, exact for hand motions in its range.
    The condition number is sqrt(lambda_max / lambda_min) of the Gram matrix (Cholesky solve and
    eigenvalues: 25 us against 50-70 us for the SVD; the Gram matrix squares the condition number, which
    costs digits only near a singularity, where the law stops anyway). Returns (J_e^+ (n, 12), condition;
    inf and a zero matrix when the Gram matrix is not positive definite).
    """
    wide = J_e.shape[1] >= J_e.shape[0]
    gram = J_e @ J_e.T if wide else J_e.T @ J_e
    _, x, info = lapack.dposv(gram, J_e if wide else J_e.T)    # gram^-1 J_e (wide) or gram^-1 J_e^T (tall)
    eigenvalues, _, eig_info = lapack.dsyevd(gram, compute_v=0)
    if info != 0 or eig_info != 0 or eigenvalues[0] <= 0:
        return np.zeros(J_e.T.shape), float("inf")
    return (x.T if wide else x), float(np.sqrt(eigenvalues[-1] / eigenvalues[0]))


def reduced_dynamics(H, n, J_h):
    """Joint-space dynamics M q-ddot + C = tau - J^T F with the base eliminated, Zhao et al. eq. (12).

    H : (nr, nr) robot mass matrix; n : (nr,) robot bias forces; J_h : (12, nr). Returns
    `components.control.zhao.ReducedDynamics`(M (n, n), C (n,), J (12, n)): the base rows
    H_b V_0-dot + H_bm q-ddot + n_b = -J_b^T F give M = H_m - H_bm^T H_b^-1 H_bm,
    C = n_m - H_bm^T H_b^-1 n_b, J = J_q - J_b H_b^-1 H_bm.
    """
    H_bm = H[:NB, NB:]
    coupling = solve(H[:NB, :NB], np.hstack((H_bm, n[:NB, None])))   # H_b^-1 [H_bm, n_b]
    M = H[NB:, NB:] - H_bm.T @ coupling[:, :-1]
    C = n[NB:] - H_bm.T @ coupling[:, -1]
    return ReducedDynamics(M, C, J_h[:, NB:] - J_h[:, :NB] @ coupling[:, :-1])


def force_decomposition(J_ce):
    """(J_ce^T)^+ and the internal-wrench projector of F = F_m + F_I, Zhao et al. eq. (14).

    J_ce : (12, 6). Returns ((J_ce^T)^+ = J_ce (J_ce^T J_ce)^-1 : (12, 6), P_N = E_12 - (J_ce^T)^+ J_ce^T
    : (12, 12)); F_I = P_N F lies in the 6-dimensional null space of J_ce^T (J_ce^T F_I = 0).
    """
    pseudo_inverse = solve(J_ce.T @ J_ce, J_ce.T).T
    return pseudo_inverse, _E12 - pseudo_inverse @ J_ce.T


def grasp_matrix(r):
    """J_ce of the closed-chain relation J_e q-dot = J_ce X_c-dot, Zhao et al. eq. (15).

    r : (2, 3) weld points minus the object centroid, in I. Returns J_ce : (12, 6): each hand's
    twist v_ei = v_c + omega_c x r_i, omega_ei = omega_c; J_ce^T F is the object's resultant (13).
    """
    J_ce = _STACKED_E6.copy()
    J_ce[0:3, 3:6], J_ce[6:9, 3:6] = pin.skew(-r[0]), pin.skew(-r[1])
    return J_ce


def grasp_matrix_rate(r, omega_c):
    """J_ce-dot X_c-dot of eq. (16), exact: each weld point's centripetal acceleration omega x (omega x r_i).

    r : (2, 3); omega_c : (3,). Returns (12,).
    """
    w = pin.skew(omega_c)
    centripetal = w @ (w @ r.T)    # (3, 2)
    out = np.zeros(12)
    out[0:3], out[6:9] = centripetal[:, 0], centripetal[:, 1]
    return out


def attitude_error(R_d, R):
    """Attitude error of the servo law (19) on SO(3): (phi, R_e) with R_e = R_d R^T and phi = log(R_e) in I, (3,).

    R_d, R : (3, 3) desired and measured attitudes (body to I). phi is the rotation vector that
    turns the object onto its desired attitude, |phi| its angle (< pi); about z it is theta_d - theta.
    """
    R_e = R_d @ R.T
    return pin.log3(R_e), R_e


def servo_acceleration(desired, measured, gains):
    """Commanded object acceleration X_c-ddot (6,) of Zhao et al.'s position law (19), in I.

    desired : (p_d, R_d, V_d, A_d), measured : (p, R, V) with p (3,), R (3, 3), V = (v, omega) (6,),
    A_d = (a_d, alpha_d) (6,); gains : (K_p, K_v) scalars. Position: a_d + K_v (v_d - v) + K_p (p_d - p),
    so e = p_d - p obeys e'' + K_v e' + K_p e = 0 exactly (eq. 22). Attitude (the paper leaves it open):
    phi = log(R_d R^T) and the rate error omega_e = omega_d - R_e omega, the rate of R_e (R_e' = [omega_e]x R_e);
    the command R_e^T (alpha_d + K_v omega_e + K_p phi - omega_e x omega_d) makes
    omega_e' + K_v omega_e + K_p phi = 0 exactly, and phi' = J_l(phi)^-1 omega_e = omega_e - phi x omega_e / 2 + ...
    (J_l the left Jacobian of SO(3)), so phi'' + K_v phi' + K_p phi = 0 holds to second order in the
    error (Bullo and Murray, Automatica 35, 1999, on SO(3)); about a fixed axis, exactly. In the plane it
    is the planar law: theta_d - theta, omega_d - omega, alpha_d.
    """
    p_d, R_d, V_d, A_d = desired
    p, R, V = measured
    K_p, K_v = gains
    phi, R_e = attitude_error(R_d, R)
    omega_e = V_d[3:] - R_e @ V[3:]
    alpha = R_e.T @ (A_d[3:] + K_v * omega_e + K_p * phi - pin.skew(omega_e) @ V_d[3:])
    return np.concatenate((A_d[:3] + K_v * (V_d[:3] - V[:3]) + K_p * (p_d - p), alpha))

