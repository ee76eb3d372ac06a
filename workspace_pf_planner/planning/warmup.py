# SPDX-License-Identifier: Apache-2.0
# Copyright 2026 The workspace_pf_planner authors
"""Loading the compiled kernels before the first plan needs them."""

import numpy as np

from ..collision.robot_geometry import RobotGeometry
from ..collision.shapes import Obstacle
from ..collision.world import CollisionWorld
from ..execution.limits import JointLimits
from ..execution.timing import smooth_trajectory
from ..model.transforms import pose_matrix
from ..params import PlannerParameters
from ..perception.warmup import load_cloud_kernels
from ..model.robot_model import RobotModel
from .budget import Budget
from .descent import descend
from .field import PotentialField
from .motion_check import MotionChecker
from .pose_goal import pose_control_points, pose_targets, pose_test, PoseGoal
from .pose_search import seed_descents

# A two-joint arm of boxes: the compiled kernels take any robot's arrays with the same types,
# so loading them for this one loads them for every robot.
_KERNEL_LOAD_URDF = """<robot name="kernel_load">
  <link name="base"/>
  <joint name="j1" type="revolute"><parent link="base"/><child link="l1"/>
    <axis xyz="0 0 1"/><limit lower="-3" upper="3" velocity="1" effort="1"/></joint>
  <link name="l1"><collision><origin xyz="0.25 0 0"/><geometry><box size="0.5 0.1 0.1"/>
    </geometry></collision></link>
  <joint name="j2" type="prismatic"><parent link="l1"/><child link="l2"/>
    <origin xyz="0.5 0 0"/><axis xyz="1 0 0"/><limit lower="0" upper="0.2" velocity="1"
    effort="1"/></joint>
  <link name="l2"><collision><origin xyz="0.25 0 0"/><geometry><box size="0.5 0.1 0.1"/>
    </geometry></collision></link>
</robot>"""


def load_compiled_kernels() -> None:
    """Run every compiled kernel once (``kernels``): a descent near a box with a small arm.

    A process's first call of each kernel loads it from numba's cache, or compiles it (tens of
    seconds, once per install, when the cache is missing or older than the source): the node
    does this at start, before its first goal.
    """
    model = RobotModel.from_urdf_string(_KERNEL_LOAD_URDF)
    robot = RobotGeometry(model, sample_always_colliding=0)
    q = np.array([0.3, 0.1])
    tool = model.link_pose_array(q)[-1, :3, 3]
    world = CollisionWorld(robot, [Obstacle('kernel_load', 'box', pose_matrix(tool + 0.05),
                                            size=(0.05, 0.05, 0.05))])
    # No time limit: compiling the field's kernels inside the descent's first evaluation
    # takes longer than a plan's budget, and the descent's loop must still run.
    params = PlannerParameters().replace(time_limit=3600.0)
    descend(PotentialField(world, params, q), np.zeros(2), q, Budget(params),
            MotionChecker(world, params))
    MotionChecker(world, params).verifier.load_kernels(q)  # the verification's bounds
    world.in_collision(q, exact=False)  # the search's check (kernels.first_sphere_contact)
    world.clearance(np.array([q, q + 0.05]))  # the reported clearance (kernels.obstacle_bounds)
    model.points_jacobians(q, np.array([1]), tool[None])
    goal = PoseGoal(tuple(tool), link='l2')
    points = pose_control_points(model, 'l2', 1.0, goal.position_only)
    seed_descents(model, points, pose_targets(points, goal), pose_test(model, goal, 'l2'),
                  params.switch_distance, q[None])
    # The trajectory's timing (kernels.time_optimal_squared_speeds), on a path with a corner.
    smooth_trajectory(np.array([[0.0, 0.0], [0.3, 0.1], [0.3, 0.2]]),
                      JointLimits.from_parameters(np.ones(2), 1.0, 1.0, 10.0), lambda Q: -1)
    load_cloud_kernels()
