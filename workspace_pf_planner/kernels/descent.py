# SPDX-License-Identifier: Apache-2.0
# Copyright 2026 The workspace_pf_planner authors
"""The compiled descent: normalized steps on τ until an event needs the caller.

The loop runs in compiled code and returns to Python only for what needs it (an ``Event``):
FCL's verdict on pairs the spheres could not clear, rows measured by the caller, the
straight move near the goal, the step budget. The caller answers with a ``Resume`` code.
"""

import math

import numba
import numpy as np

from .codes import Counter, Event, Resume
from .field import sphere_descent_field
from .kinematics import forward_kinematics

# Internal phase: place the candidate q + step.
_PLACE = -1
# Internal phase: compute the step at q.
_STEP = -2


@numba.njit(cache=True, nogil=True)
def pose_errors(T_link, rotation, position):
    """Position error [m] and rotation angle [rad] of a link pose (4, 4) from a goal pose.

    The angle is that of R_goalᵀ R, by atan2 of its axis part and its cosine (accurate near
    zero, where acos of the trace is not).
    """
    dx = T_link[0, 3] - position[0]
    dy = T_link[1, 3] - position[1]
    dz = T_link[2, 3] - position[2]
    E = np.zeros((3, 3))
    for i in range(3):
        for j in range(3):
            for k in range(3):
                E[i, j] += rotation[k, i] * T_link[k, j]
    cosine = 0.5 * (E[0, 0] + E[1, 1] + E[2, 2] - 1.0)
    sx, sy, sz = E[2, 1] - E[1, 2], E[0, 2] - E[2, 0], E[1, 0] - E[0, 1]
    sine = 0.5 * math.sqrt(sx * sx + sy * sy + sz * sz)
    return math.sqrt(dx * dx + dy * dy + dz * dz), math.atan2(sine, cosine)


@numba.njit(cache=True, nogil=True)
def _pose_distance(q, settings, kinematics, Q):
    """Return (position error, angle, position error + lever × angle) at ``q``."""
    Q[0] = q
    T, _, _ = forward_kinematics(Q, kinematics)
    position, angle = pose_errors(T[0, settings.pose_link], settings.pose_rotation,
                                  settings.pose_position)
    return position, angle, position + settings.pose_lever * angle


@numba.njit(cache=True, nogil=True)
def clamp_at_limits(step, q, damped, tau, lower, upper):
    """Solve the step again without the joints it pushes past their limits (in place).

    A pose goal's tool moves by the other joints then: clipped, the step would stall there
    (a joint goal's joint-space pull leads it off the limit instead).
    """
    n = q.shape[0]
    held = np.zeros(n, dtype=np.bool_)
    for _ in range(3):
        changed = False
        for i in range(n):
            if not held[i] and ((q[i] >= upper[i] and step[i] > 0.0) or
                                (q[i] <= lower[i] and step[i] < 0.0)):
                held[i] = True
                changed = True
        if not changed:
            return
        A = damped.copy()
        b = tau.copy()
        for i in range(n):
            if held[i]:
                for k in range(n):
                    A[i, k] = 0.0
                    A[k, i] = 0.0
                A[i, i] = 1.0
                b[i] = 0.0
        step[:] = np.linalg.solve(A, b)


@numba.njit(cache=True, nogil=True)
def descend(resume, state, path, counters, goal, settings, kinematics, field, extra):
    """Normalized descent steps on τ, compiled: runs until an event needs the caller.

    ``state`` (a ``DescentState``) is read and written in place, so a call resumes where
    the last stopped (``resume``, a ``Resume`` code). ``path`` (capacity, n) holds the
    accepted configurations; ``counters`` (4,) int64, indexed by ``Counter``: how many rows
    of the path are filled, the halvings of the current step, the steps taken, and the
    step count at which this call returns STEPPED. ``settings``: a ``Settings`` bundle;
    ``kinematics``: ``RobotModel.kernel_kinematics``; ``field``:
    ``PotentialField.kernel_field``; ``extra``: the candidate's ``RepulsiveRows``, with
    CANDIDATE_ROWS.

    A step is the damped Gauss-Newton step (M + λI)⁻¹ τ, cut to length α (or τ scaled to
    length α without the metric), clipped to the joint limits; a candidate that touches is
    halved up to three times. The window test: over the last ``window`` steps, little
    motion (under a tenth of window·α) and little approach to the goal (under a tenth of
    window·α) is a stall. With a pose goal (``settings.pose_link`` >= 0) q is at the goal
    when the link's pose is within the tolerances, and the approach in the window test is
    that of the pose distance (position error + lever × angle), little when under a tenth of
    the distance at the window's start.

    Returns the ``Event`` and, with NEEDS_VERDICT, the pairs FCL must decide (the contact
    pairs of ``sphere_descent_field``).
    """
    q, tau, metric = state.q, state.tau, state.metric
    candidate, step = state.candidate, state.step
    lower, upper, alpha = settings.lower, settings.upper, settings.step_size
    use_metric, window = settings.use_metric, settings.window
    n = q.shape[0]
    no_pairs = np.zeros(0, dtype=np.int64)
    Q = np.empty((1, n))
    phase = resume
    while True:
        if phase == Resume.FROM_Q and settings.pose_link >= 0:
            position, angle, _ = _pose_distance(q, settings, kinematics, Q)
            if position <= settings.position_tolerance and \
                    angle <= settings.orientation_tolerance:
                return Event.AT_GOAL, no_pairs, no_pairs, no_pairs
            if counters[Counter.STEPS] >= counters[Counter.STEP_LIMIT] or \
                    counters[Counter.FILLED] >= path.shape[0]:
                return Event.STEPPED, no_pairs, no_pairs, no_pairs
            counters[Counter.STEPS] += 1
            phase = _STEP
        elif phase == Resume.FROM_Q:
            error = 0.0
            for i in range(n):
                error += (goal[i] - q[i]) ** 2
            error = math.sqrt(error)
            if error <= settings.goal_tolerance:
                return Event.AT_GOAL, no_pairs, no_pairs, no_pairs
            if error <= settings.connect_distance and error < settings.connect_below:
                return Event.NEAR_GOAL, no_pairs, no_pairs, no_pairs
            if counters[Counter.STEPS] >= counters[Counter.STEP_LIMIT] or \
                    counters[Counter.FILLED] >= path.shape[0]:
                return Event.STEPPED, no_pairs, no_pairs, no_pairs
            counters[Counter.STEPS] += 1
            phase = _STEP
        elif phase == _STEP:
            if use_metric:
                damped = metric.copy()
                for i in range(n):
                    damped[i, i] += settings.damping
                step[:] = np.linalg.solve(damped, tau)
                if settings.pose_link >= 0:
                    clamp_at_limits(step, q, damped, tau, lower, upper)
            else:
                step[:] = tau
            norm = math.sqrt(np.sum(step * step))
            if not norm > 1e-12:
                return Event.STALLED, no_pairs, no_pairs, no_pairs
            # Normalized step of length α; a shorter Gauss-Newton step is taken whole.
            if not use_metric or norm > alpha:
                for i in range(n):
                    step[i] *= alpha / norm
            counters[Counter.HALVINGS] = 0
            phase = _PLACE
        elif phase == _PLACE:
            for i in range(n):
                candidate[i] = min(max(q[i] + step[i], lower[i]), upper[i])
            if settings.rows_from_caller:
                return Event.NEEDS_ROWS, no_pairs, no_pairs, no_pairs
            phase = Resume.CANDIDATE_ROWS
        elif phase == Resume.CANDIDATE_ROWS:
            Q[0] = candidate
            T, z, o = forward_kinematics(Q, kinematics)
            found = sphere_descent_field(candidate, T[0], z[0], o[0], field, extra)
            state.candidate_tau[:] = found[0]
            state.candidate_metric[:] = found[2]
            elements, columns, self_pairs = found[3], found[4], found[5]
            if elements.shape[0] or self_pairs.shape[0]:
                return Event.NEEDS_VERDICT, elements, columns, self_pairs
            phase = Resume.CANDIDATE_CLEAR
        elif phase == Resume.CANDIDATE_TOUCHING:
            counters[Counter.HALVINGS] += 1
            if counters[Counter.HALVINGS] >= 4:
                return Event.STALLED, no_pairs, no_pairs, no_pairs
            for i in range(n):
                step[i] *= 0.5
            phase = _PLACE
        else:  # CANDIDATE_CLEAR: take the step
            q[:] = candidate
            tau[:] = state.candidate_tau
            metric[:] = state.candidate_metric
            filled = counters[Counter.FILLED]
            path[filled] = q
            counters[Counter.FILLED] = filled + 1
            phase = Resume.FROM_Q
            if filled >= window and settings.pose_link >= 0:
                progress = math.sqrt(np.sum((q - path[filled - window]) ** 2))
                before = _pose_distance(path[filled - window], settings, kinematics, Q)[2]
                approach = before - _pose_distance(q, settings, kinematics, Q)[2]
                if progress < 0.1 * window * alpha and approach < 0.1 * before:
                    return Event.STALLED, no_pairs, no_pairs, no_pairs
            elif filled >= window:
                before = path[filled - window]
                progress = math.sqrt(np.sum((q - before) ** 2))
                approach = math.sqrt(np.sum((goal - before) ** 2)) - \
                    math.sqrt(np.sum((goal - q) ** 2))
                if progress < 0.1 * window * alpha and approach < 0.1 * window * alpha:
                    # Stalled or creeping: little motion and little approach over a window.
                    return Event.STALLED, no_pairs, no_pairs, no_pairs
