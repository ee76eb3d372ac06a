# SPDX-License-Identifier: Apache-2.0
# Copyright 2026 The workspace_pf_planner authors
"""The compiled kernels: the descent's event protocol, forward kinematics, point Jacobians.

The descent is driven as ``Planner._descend`` drives it (the same bundles, the same types, so
the compiled code is the planner's), on the real two-link arm and Panda.
"""

import os

import numpy as np
import pytest
import yourdfpy

from conftest import config_path, PANDA_READY
from workspace_pf_planner import kernels
from workspace_pf_planner.collision.robot_geometry import RobotGeometry
from workspace_pf_planner.collision.shapes import Obstacle
from workspace_pf_planner.collision.world import CollisionWorld
from workspace_pf_planner.model.transforms import pose_matrix
from workspace_pf_planner.kernels import Counter, Event, Resume
from workspace_pf_planner.params import PlannerParameters
from workspace_pf_planner.planning.field import PotentialField

NO_ROWS = kernels.RepulsiveRows(np.zeros(0, dtype=np.int64), np.zeros((0, 3)), np.zeros(0),
                                np.zeros((0, 3)), np.zeros(0), np.zeros(0))
TWO_LINK_GOAL = (1.2, -0.4)


class Descent:
    """The compiled descent's inputs, built as the planner builds them, and its calls."""

    def __init__(self, field, q0, capacity=100):
        self.field = field
        model, params = field.model, field.params
        n = model.dof
        q = np.array(q0, dtype=float)
        tau, _, metric, _ = field.evaluate(q)
        self.state = kernels.DescentState(
            q, np.ascontiguousarray(tau), np.ascontiguousarray(metric), np.empty(n),
            np.empty(n), np.empty((n, n)), np.empty(n))
        self.path = np.full((capacity, n), np.nan)  # rows not filled stay NaN
        self.path[0] = q
        self.counters = np.array([1, 0, 0, 0], dtype=np.int64)
        self.goal = np.ascontiguousarray(field.q_goal, dtype=float)
        self.settings = kernels.Settings(
            model.lower_limits, model.upper_limits, float(params.step_size),
            bool(params.use_metric), float(params.metric_damping),
            float(params.goal_tolerance), float(params.goal_connect_distance), np.inf,
            int(params.stall_window), field.world.has_mesh_obstacles)

    def run(self, resume, step_limit, extra=NO_ROWS):
        """Call the descent with the counters' step limit set; return its event and pairs."""
        self.counters[Counter.STEP_LIMIT] = step_limit
        return kernels.descend(resume, self.state, self.path, self.counters, self.goal,
                               self.settings, self.field.model.kernel_kinematics,
                               self.field.kernel_field, extra)

    def filled(self):
        """Return the accepted configurations."""
        return self.path[:self.counters[Counter.FILLED]]

    def placed(self, q, step):
        """Return the candidate ``q + step`` as the descent places it: within the limits."""
        return np.clip(q + step, self.settings.lower, self.settings.upper)


def two_link_field(model, obstacles=(), **changes):
    """Return the two-link arm's field toward TWO_LINK_GOAL, with parameter changes."""
    params = PlannerParameters.from_yaml(config_path('two_link.yaml')).replace(**changes)
    world = CollisionWorld(RobotGeometry(model), list(obstacles))
    return PotentialField(world, params, np.array(TWO_LINK_GOAL))


def test_steps_until_the_step_limit_filling_the_path(two_link_model):
    """Show STEPPED at the step limit, the counters and path rows, and resuming from q."""
    descent = Descent(two_link_field(two_link_model), np.zeros(2))
    alpha = descent.settings.step_size
    event, elements, columns, pairs = descent.run(Resume.FROM_Q, 10)
    assert event == Event.STEPPED
    assert len(elements) == len(columns) == len(pairs) == 0
    assert descent.counters.tolist() == [11, 0, 10, 10]  # FILLED, HALVINGS, STEPS, LIMIT
    path = descent.filled()
    np.testing.assert_array_equal(path[-1], descent.state.q)
    assert np.isnan(descent.path[11:]).all()
    # Far from the goal each Gauss-Newton step is longer than α: cut to α.
    np.testing.assert_allclose(np.linalg.norm(np.diff(path, axis=0), axis=1), alpha)
    goal = np.array(TWO_LINK_GOAL)
    assert np.linalg.norm(goal - path[-1]) < np.linalg.norm(goal - path[0]) - 5 * alpha
    first = path.copy()
    event, *_ = descent.run(Resume.FROM_Q, 15)
    assert event == Event.STEPPED
    assert descent.counters[Counter.STEPS] == 15 and descent.counters[Counter.FILLED] == 16
    np.testing.assert_array_equal(descent.path[:11], first)


def test_stops_when_the_path_is_full(two_link_model):
    """Show STEPPED once the path has no free row, whatever the step limit."""
    descent = Descent(two_link_field(two_link_model), np.zeros(2), capacity=4)
    event, *_ = descent.run(Resume.FROM_Q, 1000)
    assert event == Event.STEPPED
    assert descent.counters[Counter.FILLED] == 4 and descent.counters[Counter.STEPS] == 3


def test_reports_near_goal_then_at_goal(panda_model):
    """Show NEAR_GOAL within the connect distance, below connect_below only, then AT_GOAL."""
    params = PlannerParameters.from_yaml(config_path('panda.yaml'))
    # Without self-repulsion (the links near each other at the goal) the field's minimum is
    # the goal itself.
    world = CollisionWorld(RobotGeometry(panda_model, self_collision=False), [])
    goal = np.array(PANDA_READY)
    field = PotentialField(world, params, goal)
    q0 = goal + np.array([0.15, -0.1, 0.1, 0.15, -0.1, 0.1, 0.1])
    distance = np.linalg.norm(goal - q0)
    assert params.goal_tolerance < distance <= params.goal_connect_distance
    descent = Descent(field, q0, capacity=2001)
    event, *_ = descent.run(Resume.FROM_Q, 2000)
    assert event == Event.NEAR_GOAL
    assert descent.counters[Counter.STEPS] == 0  # decided before any step
    # As the planner retries after a failed straight move: only once 30 % closer.
    descent.settings = descent.settings._replace(connect_below=0.7 * distance)
    event, *_ = descent.run(Resume.FROM_Q, 2000)
    assert event == Event.NEAR_GOAL
    assert descent.counters[Counter.STEPS] > 0
    assert np.linalg.norm(goal - descent.state.q) < 0.7 * distance
    descent.settings = descent.settings._replace(connect_below=0.0)
    event, *_ = descent.run(Resume.FROM_Q, 2000)
    assert event == Event.AT_GOAL
    assert np.linalg.norm(goal - descent.state.q) <= params.goal_tolerance
    np.testing.assert_array_equal(descent.filled()[-1], descent.state.q)


def test_stalls_where_the_field_vanishes(two_link_model):
    """Show STALLED without a step where τ is zero (no attraction, no obstacle)."""
    field = two_link_field(two_link_model, attractive_gain=0.0, joint_attraction_gain=0.0)
    descent = Descent(field, np.zeros(2))
    event, *_ = descent.run(Resume.FROM_Q, 100)
    assert event == Event.STALLED
    assert descent.counters[Counter.STEPS] == 1 and descent.counters[Counter.FILLED] == 1


def test_stalls_when_a_window_makes_no_progress(two_link_model):
    """Show STALLED once a window of steps creeps: joint 1 held at its limit, joint 2 slowing."""
    window = 5
    params = PlannerParameters.from_yaml(config_path('two_link.yaml')).replace(
        stall_window=window)
    world = CollisionWorld(RobotGeometry(two_link_model), [])
    upper = two_link_model.upper_limits[0]
    # The goal lies past joint 1's upper limit (and the connect distance): τ pushes joint 1
    # against the limit, and joint 2 slides toward the best pose there.
    field = PotentialField(world, params, np.array([upper + 1.0, 0.0]))
    descent = Descent(field, np.array([upper, 0.0]), capacity=2001)
    event, *_ = descent.run(Resume.FROM_Q, 2000)
    assert event == Event.STALLED
    steps = descent.counters[Counter.STEPS]
    assert window < steps < 2000 and descent.counters[Counter.FILLED] == steps + 1
    path = descent.filled()
    assert np.all(path[:, 0] == upper)  # every step clipped to the limit
    goal = descent.goal
    before, q = path[-1 - window], path[-1]
    small = 0.1 * window * params.step_size
    assert np.linalg.norm(q - before) < small
    assert np.linalg.norm(goal - before) - np.linalg.norm(goal - q) < small
    # The window before it was not a stall yet.
    before, q = path[-2 - window], path[-2]
    assert np.linalg.norm(q - before) >= small or \
        np.linalg.norm(goal - before) - np.linalg.norm(goal - q) >= small


def ball_on_the_first_candidate(model):
    """Return a ball on link2 at the first candidate of a 0.4 rad descent step, out of reach.

    With no obstacle the first step is known; a ball there, farther than ρ0 from the arm at
    the start, leaves that step as it was and touches its candidate.
    """
    field = two_link_field(model, step_size=0.4, use_metric=False)
    tau = field.torque(np.zeros(2))[0]
    candidate = 0.4 * tau / np.linalg.norm(tau)
    middle = model.link_transforms(candidate)['link2'] @ np.array([0.5, 0.0, 0.0, 1.0])
    return Obstacle('ball', 'sphere', pose_matrix(tuple(middle[:3])), radius=0.1)


def test_touching_candidate_needs_the_verdict_and_halves(two_link_model):
    """Show NEEDS_VERDICT with the pairs FCL decides; touching halves the step, counted once."""
    ball = ball_on_the_first_candidate(two_link_model)
    field = two_link_field(two_link_model, [ball], step_size=0.4, use_metric=False)
    world = field.world
    assert world.clearance(np.zeros((1, 2))) > field.params.influence_distance
    descent = Descent(field, np.zeros(2))
    event, elements, columns, pairs = descent.run(Resume.FROM_Q, 1)
    assert event == Event.NEEDS_VERDICT
    assert len(elements) > 0 and np.all(columns == 0) and len(pairs) == 0
    assert {two_link_model.link_names[link]
            for link in world.robot.element_links[elements]} == {'link2'}
    state = descent.state
    np.testing.assert_allclose(np.linalg.norm(state.step), 0.4)
    np.testing.assert_array_equal(state.candidate, descent.placed(state.q, state.step))
    assert world.sphere_contact(state.candidate, elements, columns, pairs)
    halvings = 0
    while event == Event.NEEDS_VERDICT:  # answer as the planner does
        touching = world.sphere_contact(state.candidate, elements, columns, pairs)
        step = state.step.copy()
        event, elements, columns, pairs = descent.run(
            Resume.CANDIDATE_TOUCHING if touching else Resume.CANDIDATE_CLEAR, 1)
        if touching:
            halvings += 1
            np.testing.assert_array_equal(state.step, 0.5 * step)
    assert event == Event.STEPPED and halvings >= 1
    assert descent.counters[Counter.STEPS] == 1 and descent.counters[Counter.FILLED] == 2
    assert descent.counters[Counter.HALVINGS] == halvings
    taken = descent.filled()[-1]
    np.testing.assert_allclose(np.linalg.norm(taken), 0.4 / 2 ** halvings)
    assert not world.in_collision(taken, exact=False)


def test_clear_verdict_takes_the_candidate_with_its_field(two_link_model):
    """Show CANDIDATE_CLEAR takes the candidate as it is, with τ and M measured there."""
    ball = ball_on_the_first_candidate(two_link_model)
    field = two_link_field(two_link_model, [ball], step_size=0.4, use_metric=False)
    descent = Descent(field, np.zeros(2))
    event, *_ = descent.run(Resume.FROM_Q, 1)
    assert event == Event.NEEDS_VERDICT
    candidate = descent.state.candidate.copy()
    event, *_ = descent.run(Resume.CANDIDATE_CLEAR, 1)  # the caller's verdict is final
    assert event == Event.STEPPED
    np.testing.assert_array_equal(descent.state.q, candidate)
    np.testing.assert_array_equal(descent.filled()[-1], candidate)
    tau, _, metric, touching = field.evaluate(candidate)
    assert touching
    np.testing.assert_array_equal(descent.state.tau, tau)
    np.testing.assert_array_equal(descent.state.metric, metric)


def test_rows_from_the_caller(two_link_model, panda_share):
    """Show NEEDS_ROWS at each candidate near a mesh, its rows used, and four halvings stall."""
    hand = os.path.join(panda_share, 'example-robot-data', 'robots', 'panda_description',
                        'meshes', 'collision', 'hand.stl')
    mesh = Obstacle('hand', 'mesh', pose_matrix((1.5, -0.25, 0.0)), mesh_path=hand)
    field = two_link_field(two_link_model, [mesh], use_metric=False)
    assert field.world.has_mesh_obstacles
    descent = Descent(field, np.zeros(2))
    assert descent.settings.rows_from_caller
    state = descent.state
    event, elements, columns, pairs = descent.run(Resume.FROM_Q, 10)
    assert event == Event.NEEDS_ROWS
    assert len(elements) == len(columns) == len(pairs) == 0
    assert descent.counters[Counter.STEPS] == 1 and descent.counters[Counter.FILLED] == 1
    np.testing.assert_array_equal(state.candidate, descent.placed(state.q, state.step))
    first = state.candidate.copy()
    rows, touching = field.measured_rows(first)
    assert len(rows.links) > 0 and not touching
    event, *_ = descent.run(Resume.CANDIDATE_ROWS, 10, rows)
    assert event == Event.NEEDS_ROWS  # the first step taken, the second placed
    assert descent.counters[Counter.STEPS] == 2 and descent.counters[Counter.FILLED] == 2
    np.testing.assert_array_equal(descent.filled()[-1], first)
    tau = field.evaluate(first)[0]
    np.testing.assert_array_equal(state.tau, tau)
    without_rows = kernels.sphere_descent_field(first, *field.model.joint_frames(first),
                                                field.kernel_field, NO_ROWS)[0]
    assert not np.allclose(without_rows, tau)  # the mesh's rows push
    step = state.step.copy()
    for halvings in range(1, 4):
        event, *_ = descent.run(Resume.CANDIDATE_TOUCHING, 10)
        assert event == Event.NEEDS_ROWS
        assert descent.counters[Counter.HALVINGS] == halvings
        np.testing.assert_array_equal(state.step, step / 2 ** halvings)
        np.testing.assert_array_equal(state.candidate, descent.placed(state.q, state.step))
    event, *_ = descent.run(Resume.CANDIDATE_TOUCHING, 10)
    assert event == Event.STALLED
    assert descent.counters[Counter.STEPS] == 2 and descent.counters[Counter.FILLED] == 2


def test_forward_kinematics_matches_link_transforms_and_yourdfpy(panda_model, panda_urdf):
    """Show batched link poses equal link_transforms', and joint axes and origins yourdfpy's."""
    urdf = yourdfpy.URDF.load(panda_urdf, build_scene_graph=True, load_meshes=False)
    root = panda_model.link_names[0]
    Q = np.random.default_rng(0).uniform(*panda_model.sampling_bounds(), (4, panda_model.dof))
    T, z, o = kernels.forward_kinematics(Q, panda_model.kernel_kinematics)
    assert T.shape == (4, len(panda_model.link_names), 4, 4)
    assert z.shape == o.shape == (4, len(panda_model.variable_names), 3)
    for k, q in enumerate(Q):
        transforms = panda_model.link_transforms(q)
        for i, name in enumerate(panda_model.link_names):
            np.testing.assert_array_equal(T[k, i], transforms[name])
        values = panda_model.variable_values(q)
        urdf.update_cfg({name: values[name] for name in urdf.actuated_joint_names})
        for v, name in enumerate(panda_model.variable_names):
            joint = urdf.joint_map[name]
            T_world_joint = urdf.get_transform(joint.parent, root) @ joint.origin
            np.testing.assert_allclose(z[k, v], T_world_joint[:3, :3] @ joint.axis, atol=1e-10)
            np.testing.assert_allclose(o[k, v], T_world_joint[:3, 3], atol=1e-10)


@pytest.mark.parametrize('robot', ['panda_model', 'polygon_model'])
def test_point_jacobians_match_finite_differences(request, robot):
    """Show point Jacobians of points on every link match central differences of their FK."""
    model = request.getfixturevalue(robot)
    kinematics = model.kernel_kinematics
    rng = np.random.default_rng(1)
    links = np.arange(len(model.link_names), dtype=np.int64)
    local = rng.normal(size=(len(links), 3)) * 0.1

    def points(q):
        T = kernels.forward_kinematics(q[None], kinematics)[0][0]
        return np.einsum('pij,pj->pi', T[links, :3, :3], local) + T[links, :3, 3]

    low, high = model.sampling_bounds()
    for q in rng.uniform(low, high, (3, model.dof)):
        _, z, o = kernels.forward_kinematics(q[None], kinematics)
        J = kernels.point_jacobians(z[0], o[0], model.kernel_jacobians, links, points(q))
        h = 1e-6
        numeric = np.stack([(points(q + h * e) - points(q - h * e)) / (2 * h)
                            for e in np.eye(model.dof)], axis=-1)
        np.testing.assert_allclose(J, numeric, atol=1e-7)
        assert np.any(J != 0.0)
