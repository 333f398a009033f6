"""Every joint solution of the IRB 1600 model for a batch of flange poses, in closed form.

The model's arm is a shoulder offset and two links moving in one vertical plane (joints 2 and 3
turn about parallel axes), and its wrist is spherical: the axes of joints 4, 5 and 6 meet at the
wrist centre, 0.065 m behind the flange. So the wrist centre fixes joints 1-3 (the base turned to
it or away from it, the elbow up or down) and the flange's orientation relative to the forearm
fixes joints 4-6 as X-Y-X Euler angles (the wrist either way round); joints 4 and 6 may in
addition turn a whole turn either way where their ranges allow. This is Pieper's result for arms
with a spherical wrist (B. Siciliano et al., *Robotics: Modelling, Planning and Control*, 2009,
section 2.12); the geometry is ``irb1600.RobotVariant.urdf``'s.

``InverseKinematics`` uses these to pick the joint angles a Newton solve from its seeds would
converge to, without iterating, and keeps its Newton steps for the frames the choice leaves open.
"""

from itertools import product

import numpy as np

from robot_model.irb1600 import FOREARM_M, SHOULDER_M, WRIST_TO_FLANGE_M

_TURNS = 2.0 * np.pi
_TOOL0_FROM_LINK6 = np.array([[0.0, 0.0, 1.0], [0.0, 1.0, 0.0], [-1.0, 0.0, 0.0]])
"""The fixed turn of ``tool0`` on link 6, about y by 90 degrees (the URDF's ``link_6-tool0``)."""
_WHOLE_TURNS = np.array([[t1, 0.0, 0.0, t4, 0.0, t6] for t1, t4, t6 in
                         product((-_TURNS, 0.0, _TURNS), (-_TURNS, 0.0, _TURNS), np.arange(-2, 3) * _TURNS)])
"""Whole turns of joints 1, 4 and 6 added to each configuration (their ranges reach past a half turn)."""


def joint_solutions(upper_arm_m: float, limits_rad, rotations, translations) -> tuple:
    """Joint angles reaching each flange pose, every configuration within the joint ranges.

    Parameters
    ----------
    upper_arm_m : float
        The variant's upper arm (joint 2 to joint 3, m).
    limits_rad : array, shape (6, 2)
        Joint ranges (rad).
    rotations, translations : arrays, shapes (n, 3, 3) and (n, 3)
        The flange poses in the base frame (m).

    Returns
    -------
    q_rad : ndarray, shape (n, k, 6)
        Candidate joint angles; NaN rows where a configuration has no solution or leaves a range.
    faces_target, elbow_up : ndarray of bool, shape (k,)
        Per candidate column: joint 1 turned towards the wrist centre (not away); the elbow branch
        that passes through joint 3 at 0.
    """
    rotations, translations = np.asarray(rotations, float), np.asarray(translations, float)
    wrist = translations - WRIST_TO_FLANGE_M * rotations[:, :, 2]
    heading = np.arctan2(wrist[:, 1], wrist[:, 0])
    radial = np.hypot(wrist[:, 0], wrist[:, 1])
    height = wrist[:, 2] - SHOULDER_M[2]
    configurations, faces, elbows = [], [], []
    for towards, up in product((True, False), (True, False)):
        q1 = heading if towards else heading + np.pi
        across = (radial if towards else -radial) - SHOULDER_M[0]
        q2, q3 = _arm(across, height, upper_arm_m, up)
        q4, q5, q6 = _wrist(rotations, q1, q2 + q3)
        for flipped in (False, True):
            # The wrist the other way round: Rx(q4 + pi) Ry(-q5) Rx(q6 + pi) is the same turn.
            turns = (_wrapped(q4 + np.pi), -q5, _wrapped(q6 + np.pi)) if flipped else (q4, q5, q6)
            configurations.append(np.stack([q1, q2, q3, *turns], axis=-1))
            faces.append(towards)
            elbows.append(up)
    q = (np.stack(configurations, axis=1)[:, :, None, :] + _WHOLE_TURNS).reshape(len(wrist), -1, 6)
    faces, elbows = (np.repeat(flags, len(_WHOLE_TURNS)) for flags in (faces, elbows))
    q[:, :, 2] = _into_range(q[:, :, 2], limits_rad[2])
    inside = np.all((q >= limits_rad[:, 0]) & (q <= limits_rad[:, 1]), axis=-1)
    q[~inside] = np.nan
    return q, faces, elbows


def _arm(across, height, upper_arm_m, elbow_up):
    # In the arm's plane, from joint 2: x = a sin q2 + b cos q2 and z = a cos q2 - b sin q2, with
    # a = L - F sin q3 and b = F cos q3; the distance fixes sin q3, and q2 follows from (x, z).
    length, forearm = upper_arm_m, FOREARM_M
    with np.errstate(invalid="ignore"):
        sine = (length ** 2 + forearm ** 2 - across ** 2 - height ** 2) / (2.0 * length * forearm)
        q3 = np.arcsin(sine) if elbow_up else np.pi - np.arcsin(sine)
    a, b = length - forearm * np.sin(q3), forearm * np.cos(q3)
    q2 = np.arctan2(a * across - b * height, a * height + b * across)
    return q2, q3


def _wrist(rotations, q1, q23):
    # The forearm's frame is Rz(q1) Ry(q2 + q3); the wrist turns it by Rx(q4) Ry(q5) Rx(q6), q5 >= 0 here.
    c1, s1, c23, s23 = np.cos(q1), np.sin(q1), np.cos(q23), np.sin(q23)
    forearm = np.zeros((len(q1), 3, 3))
    forearm[:, 0] = np.stack([c1 * c23, -s1, c1 * s23], axis=-1)
    forearm[:, 1] = np.stack([s1 * c23, c1, s1 * s23], axis=-1)
    forearm[:, 2] = np.stack([-s23, np.zeros_like(q1), c23], axis=-1)
    w = np.einsum("nji,njk,lk->nil", forearm, rotations, _TOOL0_FROM_LINK6)
    q5 = np.arctan2(np.hypot(w[:, 1, 0], w[:, 2, 0]), w[:, 0, 0])
    return np.arctan2(w[:, 1, 0], -w[:, 2, 0]), q5, np.arctan2(w[:, 0, 1], w[:, 0, 2])


def _wrapped(angle):
    """The angle in (-pi, pi]."""
    return np.pi - np.mod(np.pi - angle, 2.0 * np.pi)


def _into_range(angle, limits):
    """The angle, or it less a whole turn, whichever lies in ``limits`` (joint 3 spans more than a half turn)."""
    return np.where(angle > limits[1], angle - _TURNS, angle)


def flange_poses(upper_arm_m: float, q_rad) -> tuple:
    """Forward kinematics of many joint vectors at once: flange rotations (K, 3, 3) and positions (K, 3), m.

    The same chain as ``Robot.flange_pose`` (Pinocchio, one pose a call), as products of the
    joints' elementary turns, for the thousands of samples a timed cut is re-checked at.
    """
    q = np.atleast_2d(np.asarray(q_rad, float))
    turn = [_elementary(axis, q[:, j]) for j, axis in enumerate("zyyxyx")]
    arm = turn[0] @ turn[1]
    forearm = arm @ turn[2]
    wrist = forearm @ turn[3] @ turn[4]
    rotations = wrist @ turn[5] @ _TOOL0_FROM_LINK6
    positions = (np.asarray(SHOULDER_M) @ turn[0].transpose(0, 2, 1) + arm[:, :, 2] * upper_arm_m
                 + forearm[:, :, 0] * FOREARM_M + wrist[:, :, 0] * WRIST_TO_FLANGE_M)
    return rotations, positions


def _elementary(axis: str, angle) -> np.ndarray:
    c, s, one, zero = np.cos(angle), np.sin(angle), np.ones_like(angle), np.zeros_like(angle)
    rows = {"x": ((one, zero, zero), (zero, c, -s), (zero, s, c)),
            "y": ((c, zero, s), (zero, one, zero), (-s, zero, c)),
            "z": ((c, -s, zero), (s, c, zero), (zero, zero, one))}[axis]
    return np.stack([np.stack(row, axis=-1) for row in rows], axis=-2)
