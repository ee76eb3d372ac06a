# SPDX-License-Identifier: Apache-2.0
# Copyright 2026 The workspace_pf_planner authors
"""Conservative advancement: verifying that a straight joint-space motion touches nothing.

At a checked configuration every distance that may close (each link element to the
obstacles, each checked element pair) is bounded from below on the convex hulls, which contain
the exact meshes, and divided by how fast the motion can close it: 0.8 of that fraction of the
motion, either way, is free of that contact (the margin covers FCL's small distance errors).
The bounds are first taken in one batch at configurations ``CERTIFY_SPACING`` apart, FCL
measuring the pairs whose free spans do not meet (``MotionVerifier.uncertified``); stretches
left open are advanced one step at a time, each to 0.8 of the smallest fraction. Where the
hulls touch, the exact meshes decide at that configuration and the check continues at fixed
steps of robot-point motion (only non-convex links get there). A motion that comes within
``MIN_VERIFIED_CLEARANCE`` of contact is refused: it cannot be told from one that touches.
"""

import math
from typing import List, Tuple

import numpy as np

from .. import kernels
from ..collision.world import CollisionWorld

# Verified motions must keep at least this clearance [m]; closer cannot be told from contact.
MIN_VERIFIED_CLEARANCE = 1e-4
# The verification first bounds the distances at configurations this far apart in
# robot-point motion [m], all in one batch; conservative advancement one step at a time is
# left for the stretches those bounds do not cover.
CERTIFY_SPACING = 0.02
# Rows of a polyline one check may certify: beyond a few dozen dense samples the travel
# bounds have outgrown any clearance.
POLYLINE_WINDOW = 48
POLYLINE_MIN_WINDOW = 4
# Conservative advancement looks at the pairs within this robot-point travel [m] first, then
# within HORIZON_GROWTH times more, until the step is found or the motion's end is reached.
FIRST_HORIZON = 0.02
HORIZON_GROWTH = 4.0


class MotionVerifier:
    """Conservative advancement along straight motions of one robot among its obstacles."""

    def __init__(self, world: CollisionWorld):
        """Keep the world and the robot's lever and pair masks that bound closing speeds."""
        self.world = world
        self.model = world.model
        robot = world.robot
        self.element_levers = robot.element_levers  # (n, E)
        self.pair_a, self.pair_b = robot.self_element_pairs
        # Joints that carry both elements of a checked pair together do not change their
        # distance: (P, n) masks of the joints that do.
        self.pair_joints = robot.pair_joints
        self.element_joints = (self.element_levers > 0.0).T.astype(float)  # (E, n)
        self.terms = kernels.ClosingTerms(
            np.ascontiguousarray(self.element_levers, dtype=float),
            np.ascontiguousarray(self.element_joints), np.asarray(self.pair_a, dtype=np.int64),
            np.asarray(self.pair_b, dtype=np.int64),
            np.ascontiguousarray(self.pair_joints, dtype=float))
        self.elements = self.element_levers.shape[1]
        self._kinematics = self.model.kernel_kinematics
        self._jacobians = self.model.kernel_jacobians

    def safe_fraction(self, q: np.ndarray, delta: np.ndarray, remaining: float) -> float:
        """Return how much of the motion ``delta`` may follow ``q`` with no contact.

        Along q + s·delta a link point moves at speed at most Σ_k |Δq_k|·r_k, with r_k its
        distance from joint k's axis; r_k is measured at q (element bounding spheres) and
        grows by at most the point's motion relative to that axis (bounded by the chain
        lengths), so a point travels at most s·A + s²·B/2. Two links close at most at the
        speeds of the joints between them (joints above both carry them together). Each
        distance that may close gives its own fraction; 0.8 of the smallest is returned
        (the margin covers FCL's small distance errors). 0 when the hulls touch, -1 when
        closer than MIN_VERIFIED_CLEARANCE. The same bound holds for the motion -delta.

        Distances start as cheap lower bounds; FCL measures the pair with the smallest
        fraction, best first, until the smallest is measured or reaches ``remaining``:
        only the few pairs that limit the step cost an FCL call. The pairs are looked at
        within a short travel first (``FIRST_HORIZON``), farther only when none limits the
        step there: the same fraction as one look out to ``remaining``.
        """
        T_links = self.world.robot.pose(q)
        _, z, o = self.model.joint_frames(q)  # cached with T_links
        levers = kernels.element_lever_arms(T_links[None], z[None], o[None], self._jacobians,
                                            self.world.broad_phase.covers)
        speeds, growths = self.closing_terms(levers, np.abs(delta)[None])
        speeds, growths = speeds[0], growths[0]
        enough = remaining / 0.8
        # Pairs are looked at out to the travel of a short horizon first, then of a longer
        # one: among a cloud's boxes, the travel to ``enough`` can hold thousands of pairs.
        fastest = float(speeds[:self.elements].max(initial=0.0))
        horizon = min(enough, FIRST_HORIZON / fastest) if fastest > 0.0 else enough
        while True:
            fraction = self._smallest_fraction(q, speeds, growths, horizon)
            if fraction <= 0.0 or fraction < horizon or horizon >= enough:
                return fraction if fraction <= 0.0 else 0.8 * fraction
            horizon = min(enough, HORIZON_GROWTH * horizon)

    def _smallest_fraction(self, q: np.ndarray, speeds: np.ndarray, growths: np.ndarray,
                           horizon: float) -> float:
        """Return the smallest closing fraction at the posed q, measured below ``horizon``.

        Pairs farther than the travel to ``horizon`` are not looked at (their fractions
        exceed it); the others' bounds are replaced by FCL's best first until the smallest
        is measured or reaches ``horizon``. 0 when the hulls touch, -1 when closer than
        MIN_VERIFIED_CLEARANCE.
        """
        reach = (horizon * speeds[:self.elements]
                 + 0.5 * horizon * horizon * growths[:self.elements])
        entries, distances, columns = self.closing_bounds(q, reach)
        fractions = kernels.entry_fractions(distances[None], speeds[None], growths[None],
                                            columns, 1.0)[0]
        measured = np.zeros(len(distances), dtype=bool)
        while len(fractions):
            k = int(np.argmin(fractions))
            if measured[k] or fractions[k] >= horizon:
                break
            distance = self.measure(int(entries[k]))
            if distance <= 0.0:
                return 0.0
            if distance < MIN_VERIFIED_CLEARANCE:
                return -1.0
            measured[k] = True
            column = int(columns[k])
            fractions[k] = travel_fraction(distance, float(speeds[column]),
                                           float(growths[column]))
        return float(fractions.min(initial=np.inf))

    def closing_bounds(self, q: np.ndarray, reach: np.ndarray
                       ) -> Tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Return the entries a motion from the posed configuration q may close, and bounds.

        Entries: element-obstacle pairs e A + a (a a column of ``active_obstacles``) whose
        bound is at most ``reach`` (E,) [m] of their element, then every checked element pair
        (E A + p); their lower bounds of the distances without FCL
        (``CollisionWorld.contact_bounds``); and each entry's ``closing_terms`` column (its
        element, or E + p). ``measure`` replaces a bound by its FCL distance.
        """
        elements, obstacle_columns, gaps, pair_gaps = self.world.contact_bounds(q, reach)
        obstacles = len(self.world.active_obstacles)
        pairs = np.arange(len(pair_gaps))
        entries = np.concatenate([elements * obstacles + obstacle_columns,
                                  self.elements * obstacles + pairs])
        columns = np.concatenate([elements, self.elements + pairs]).astype(np.int64)
        return entries, np.concatenate([gaps, pair_gaps]), columns

    def pair_gaps(self, poses: np.ndarray) -> np.ndarray:
        """Return the checked element pairs' bounding-sphere gaps (K, P) at link poses (K, ...)."""
        robot = self.world.robot
        return np.ascontiguousarray(robot.pair_bounds(poses)) if robot.self_collision else \
            np.zeros((len(poses), 0))

    def frames(self, Q: np.ndarray) -> Tuple[np.ndarray, np.ndarray]:
        """Return link poses (K, L, 4, 4) and element levers (K, E, n) at Q (K, n).

        One forward kinematics for both; the levers are ``RobotModel.axis_lever_arms`` at
        the elements' bounding spheres.
        """
        T, z, o = kernels.forward_kinematics(np.ascontiguousarray(Q, dtype=float),
                                             self._kinematics)
        return T, kernels.element_lever_arms(T, z, o, self._jacobians,
                                             self.world.broad_phase.covers)

    def closing_terms(self, levers: np.ndarray, magnitudes: np.ndarray
                      ) -> Tuple[np.ndarray, np.ndarray]:
        """Return the terms bounding how fast joint motions close each ``closing_bounds`` entry.

        ``levers`` (K, E, n) are the element levers of ``axis_lever_arms`` and
        ``magnitudes`` (K, n) per-joint motions |Δq|, either broadcast along K. Returns
        speed (K, E + P) and growth (K, E + P), one column per element (serving all its
        obstacle entries) then per checked pair (``column``): the travel that can close an
        entry along s·|Δq| is at most s·speed + s²·growth/2 [m] (``safe_fraction``).
        """
        return kernels.closing_terms(np.ascontiguousarray(levers, dtype=float),
                                     np.ascontiguousarray(magnitudes, dtype=float), self.terms)

    def column(self, entry: int, obstacles: int) -> int:
        """Return the ``closing_terms`` column of a ``closing_bounds`` entry."""
        pairs = self.elements * obstacles
        return entry // obstacles if entry < pairs else self.elements + entry - pairs

    def measure(self, entry: int) -> float:
        """Return the FCL distance at the posed configuration of a ``closing_bounds`` entry."""
        world = self.world
        obstacles = len(world.active_obstacles)
        pairs = len(self.world.robot.element_links) * obstacles
        if entry < pairs:
            element, column = divmod(entry, obstacles)
            return world.obstacle_distance(element, int(world.active_obstacles[column]))
        return world.robot.pair_distance(entry - pairs)

    def uncertified(self, q_a: np.ndarray, delta: np.ndarray, total: float
                    ) -> List[Tuple[float, float]]:
        """Return the stretches [s0, s1] of q_a + s·delta that batched bounds leave open.

        At configurations ``CERTIFY_SPACING`` of robot-point motion apart, each distance
        bound gives the fraction of the motion it stays open for, forward and backward
        (0.8 of ``safe_fraction``'s bounds): a configuration clears a pair over
        [s - f, s + f]. Sweeping along the motion, a pair whose cleared span ends before the
        next configuration's begins is measured by FCL there, then at that next one; spans
        still apart, and configurations in or near contact, leave the stretch between the
        two configurations open (merged, in order). One measurement of a pair that only the
        wrist joints move clears it over many configurations.
        """
        intervals = max(1, int(math.ceil(total / CERTIFY_SPACING)))
        s = np.linspace(0.0, 1.0, intervals + 1)
        Q = q_a + s[:, None] * delta
        poses, levers = self.frames(Q)
        speeds, growths = self.closing_terms(levers, np.abs(delta)[None])
        growths = growths[:1]
        obstacles = len(self.world.active_obstacles)
        # Only the pairs that two neighbours' bounds do not clear need the sweep. Bounds are
        # refined up to CERTIFY_SPACING, the configurations' spacing: a bound beyond it
        # already clears its pair to the neighbours, so refining farther buys no FCL calls.
        columns, fractions = self.world.broad_phase.open_entries(
            poses, CERTIFY_SPACING, speeds, growths, 0.8, 1.0 / intervals)
        pairs, pair_fractions = kernels.open_entries(self.pair_gaps(poses), speeds, growths,
                                                     self.elements, 0, 0.8, 1.0 / intervals)
        columns = np.concatenate((columns, self.elements * obstacles + pairs))
        fractions = np.hstack((fractions, pair_fractions))
        if not len(columns):
            return []
        robot = self.world.robot
        elements = robot.element_poses(poses)
        measured = np.zeros(fractions.shape, dtype=bool)

        def measure(k, which):
            """Replace the bounds of columns ``which`` at configuration k by FCL's."""
            robot.pose(Q[k], poses[k], (elements[0][k], elements[1][k]))
            for c in which.tolist():
                entry = int(columns[c])
                distance = self.measure(entry)
                measured[k, c] = True
                if distance < MIN_VERIFIED_CLEARANCE:
                    fractions[k] = 0.0  # contact or nearly: stepwise advancement decides
                    measured[k] = True
                    return
                column = self.column(entry, obstacles)
                fractions[k, c] = 0.8 * travel_fraction(
                    distance, float(speeds[k, column]), float(growths[0, column]))

        reach = fractions[0].copy()  # per pair, cleared over [0, reach]
        stretches: List[Tuple[float, float]] = []
        for k in range(1, len(Q)):
            apart = np.nonzero(s[k] - fractions[k] > reach)[0]
            if len(apart):
                for j in (k - 1, k):
                    todo = apart[~measured[j, apart]]
                    if len(todo):
                        measure(j, todo)
                    reach[apart] = np.maximum(reach[apart], s[k - 1] + fractions[k - 1, apart])
                    apart = apart[s[k] - fractions[k, apart] > reach[apart]]
                    if not len(apart):
                        break
                if len(apart):
                    if stretches and stretches[-1][1] == s[k - 1]:
                        stretches[-1] = (stretches[-1][0], float(s[k]))
                    else:
                        stretches.append((float(s[k - 1]), float(s[k])))
                    reach[apart] = s[k]
            reach = np.maximum(reach, s[k] + fractions[k])
        return stretches

    def motion_valid(self, q_a: np.ndarray, delta: np.ndarray, total: float,
                     resolution: float) -> bool:
        """Return True when q_a + s·delta, s in [0, 1], keeps clear of every contact.

        ``total`` bounds any robot point's travel [m]. The batched bounds (``uncertified``)
        come first; conservative advancement (``advance``) covers the stretches they leave
        open, at ``resolution`` steps of robot-point motion where the hulls touch.
        """
        return all(self.advance(q_a, delta, total, resolution, begin, end)
                   for begin, end in self.uncertified(q_a, delta, total))

    def first_unproven(self, Q: np.ndarray, lever_arms: np.ndarray, resolution: float) -> int:
        """Return the first row of Q whose straight motion from the row before is not proven.

        The chords that batched bounds at both their ends prove (``certified_chords``) are
        free; conservative advancement (``stepwise_first_unproven``) decides each run of the
        others, in order. -1 when every chord is free; ``lever_arms`` and ``resolution`` as
        in ``stepwise_first_unproven``.
        """
        Q = np.asarray(Q, float)
        if len(Q) < 2:
            return -1
        open_ = ~self.certified_chords(Q)
        edges = np.diff(np.concatenate(([0], open_.astype(int), [0])))
        for begin, end in zip(np.flatnonzero(edges == 1), np.flatnonzero(edges == -1)):
            bad = self.stepwise_first_unproven(Q[begin:end + 1], lever_arms, resolution)
            if bad >= 0:
                return int(begin + bad)
        return -1

    def certified_chords(self, Q: np.ndarray) -> np.ndarray:
        """Return which chords Q[k] -> Q[k + 1] of a polyline (S, n) bounds prove free (S - 1,).

        All rows' distance bounds in one batch (``closing_bounds``' kind, without FCL); each
        row clears a share of the chord after it (forward) and of the chord before it
        (backward, the same bound along -delta), 0.8 of ``safe_fraction``'s fractions. A
        chord is proven when, for every distance, its two ends' shares cover it; FCL measures
        the distances of the chords the bounds leave open, at both ends, once. Distances
        closer than MIN_VERIFIED_CLEARANCE leave their chord open. A measured distance
        also covers the chords after it that its travel bound allows (the accumulated joint
        motions, full growth, as in ``stepwise_first_unproven``), so one FCL call clears
        many.
        """
        world, robot = self.world, self.world.robot
        poses, levers = self.frames(Q)  # (K, L, 4, 4), (K, E, n)
        K, obstacles = len(Q), len(world.active_obstacles)
        magnitudes = np.abs(np.diff(Q, axis=0))  # (K - 1, n)
        ahead = self.closing_terms(levers[:-1], magnitudes)
        behind = self.closing_terms(levers[1:], magnitudes)
        chords, entries = world.broad_phase.open_chords(poses, CERTIFY_SPACING, ahead, behind,
                                                        0.8)
        pair_chords, pairs = kernels.open_chords(self.pair_gaps(poses), *ahead, *behind,
                                                 self.elements, 0, 0.8)
        chords = np.concatenate((chords, pair_chords))
        entries = np.concatenate((entries, self.elements * obstacles + pairs))
        still = np.ones(len(chords), dtype=bool)  # the pairs left open so far
        if not len(chords):
            return np.ones(K - 1, dtype=bool)
        # Element frames only at the rows whose distances FCL may measure.
        rows = np.unique(np.concatenate((chords, chords + 1)))
        elements = robot.element_poses(poses[rows])
        slot = np.zeros(len(Q), dtype=int)
        slot[rows] = np.arange(len(rows))
        motion = np.concatenate((np.zeros((1, Q.shape[1])), np.cumsum(magnitudes, axis=0)))
        exact = {}

        def distance(row, entry):
            if (row, entry) not in exact:
                robot.pose(Q[row], poses[row], (elements[0][slot[row]], elements[1][slot[row]]))
                exact[row, entry] = self.measure(entry)
            return exact[row, entry]
        by_entry = np.argsort(entries, kind='stable')  # each entry's chords, in order
        starts = np.flatnonzero(np.r_[True, np.diff(entries[by_entry]) != 0])
        for first, last in zip(starts.tolist(), np.r_[starts[1:], len(by_entry)].tolist()):
            entry = int(entries[by_entry[first]])
            column = self.column(entry, obstacles)
            covered = 0  # chords before this one are proven for the entry
            for pair in by_entry[first:last].tolist():
                chord = int(chords[pair])
                if chord < covered:
                    still[pair] = False
                    continue
                d_a = distance(chord, entry)
                if d_a < MIN_VERIFIED_CLEARANCE:
                    continue
                # One measured distance covers the following chords its travel bound allows.
                reach = kernels.column_reach(levers[chord], motion, chord, POLYLINE_WINDOW,
                                             self.terms, column, 0.8 * d_a)
                if reach:
                    covered = chord + reach
                    still[pair] = False
                    continue
                d_b = distance(chord + 1, entry)
                if d_b < MIN_VERIFIED_CLEARANCE:
                    continue
                share_a = travel_fraction(d_a, float(ahead[0][chord, column]),
                                          float(ahead[1][chord, column]))
                share_b = travel_fraction(d_b, float(behind[0][chord, column]),
                                          float(behind[1][chord, column]))
                still[pair] = 0.8 * (share_a + share_b) < 1.0
        proven = np.ones(K - 1, dtype=bool)
        proven[chords[still]] = False
        return proven

    def stepwise_first_unproven(self, Q: np.ndarray, lever_arms: np.ndarray,
                                resolution: float) -> int:
        """Return the first row of Q whose straight motion from the row before is not proven.

        Conservative advancement along the whole polyline of rows (S, n), -1 when every
        chord is free. At a checked row the distances are bounded as in ``safe_fraction``;
        a robot point then travels at most speed + growth along the following chords, with
        speed and growth of ``closing_terms`` taken over the polyline's accumulated joint
        motions (the full growth, not half: the motion need not be straight). Every
        following row whose travel stays below 0.8 of every distance is certified with its
        chords, FCL measuring the limiting pairs best first; the next check starts at the
        last certified row. Where not even the next row is certified (the hulls touch, or
        it lies farther than the clearance allows), stepwise advancement (``advance``)
        decides that chord, the exact meshes where the hulls touch.
        ``lever_arms`` (n,) bound the robot-point travel of each joint's motion [m] and
        ``resolution`` is ``advance``'s.
        """
        Q = np.asarray(Q, float)
        world, robot = self.world, self.world.robot
        motion = np.concatenate((np.zeros((1, Q.shape[1])),
                                 np.cumsum(np.abs(np.diff(Q, axis=0)), axis=0)))
        i, last = 0, len(Q) - 1
        span = POLYLINE_WINDOW
        while i < last:
            q = Q[i]
            T_links = robot.pose(q)
            _, z, o = self.model.joint_frames(q)  # cached with T_links
            levers = kernels.element_lever_arms(T_links[None], z[None], o[None],
                                                self._jacobians, world.broad_phase.covers)
            window = motion[i + 1:i + 1 + span] - motion[i]  # (J, n)
            speeds, growths = self.closing_terms(levers, window)
            travel = speeds + growths  # (J, E + P), growing along the rows
            # A pair farther than the window's last travel stays open over all of it.
            entries, distances, columns = self.closing_bounds(
                q, travel[:, :self.elements].max(axis=0) / 0.8)
            reach = kernels.entry_reaches(distances, travel, columns, 0.8)
            measured = np.zeros(len(distances), dtype=bool)
            while len(reach):
                k = int(np.argmin(reach))
                if measured[k] or reach[k] == len(window):
                    break
                distance = self.measure(int(entries[k]))
                if distance < MIN_VERIFIED_CLEARANCE:
                    if distance > 0.0:
                        return max(i, 1)  # too close at row i to tell from contact
                    reach[k] = 0  # the hulls touch: advance asks the exact meshes
                    break
                measured[k] = True
                reach[k] = int(np.sum(travel[:, columns[k]] <= 0.8 * distance))
            step = int(reach.min(initial=len(window)))
            if step == 0:
                # This row's bounds do not reach the next: batching them again would not
                # either, so advancement steps along the chord.
                delta = Q[i + 1] - q
                if not self.advance(q, delta, float(np.abs(delta) @ lever_arms), resolution,
                                    0.0, 1.0):
                    return i + 1
                step = 1
            i += step
            # The next check's window: twice this step, since clearances change slowly.
            span = int(np.clip(2 * step, POLYLINE_MIN_WINDOW, POLYLINE_WINDOW))
        return -1

    def load_kernels(self, q: np.ndarray) -> None:
        """Run each of the verification's compiled kernels once, on a short motion from q.

        A process's first call of a kernel loads it from numba's cache, or compiles it
        (``planning.warmup``): the node does this before its first goal.
        """
        Q = q + np.linspace(0.0, 0.05, 4)[:, None]
        self.certified_chords(Q)
        self.uncertified(q, Q[-1] - q, 1.0)
        self.stepwise_first_unproven(Q, np.ones(len(q)), 0.01)
        self.safe_fraction(q, Q[-1] - q, 1.0)
        _, levers = self.frames(Q)
        kernels.column_reach(levers[0], np.abs(Q - q), 0, len(Q), self.terms, 0, 1.0)

    def advance(self, q_a, delta, total, resolution, s: float, end: float) -> bool:
        """Return True when conservative advancement from ``s`` to ``end`` finds no contact.

        Along q_a + s·delta, both ends checked.
        """
        while True:
            q = q_a + delta * s
            fraction = self.safe_fraction(q, delta, end - s)
            if fraction < 0.0:
                return False
            if fraction == 0.0:
                if self.world.in_collision(q, exact=True):
                    return False
                fraction = resolution / total
            if s >= end:
                return True
            s = min(s + fraction, end)


def travel_fraction(distance: float, speed: float, growth: float) -> float:
    """Return the s with s·speed + s²·growth/2 = distance (inf: nothing closes it).

    The scalar twin of ``kernels.entry_fractions``, for the one entry an FCL measurement
    updates.
    """
    if not (math.isfinite(distance) and (speed > 0.0 or growth > 0.0)):
        return math.inf
    d = max(distance, 0.0)
    fraction = 2.0 * d / (speed + math.sqrt(speed * speed + 2.0 * growth * d))
    return 0.0 if math.isnan(fraction) else fraction
