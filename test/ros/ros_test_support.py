# SPDX-License-Identifier: Apache-2.0
# Copyright 2026 The workspace_pf_planner authors
"""Helpers of the ros/ tests: markers as a publisher builds them, and a reached plan."""

from pathlib import Path

from geometry_msgs.msg import Point
import numpy as np
from visualization_msgs.msg import Marker

from workspace_pf_planner.collision.robot_geometry import RobotGeometry
from workspace_pf_planner.collision.shapes import Obstacle
from workspace_pf_planner.collision.world import CollisionWorld
from workspace_pf_planner.model.transforms import pose_matrix
from workspace_pf_planner.params import PlannerParameters
from workspace_pf_planner.planning.planner import Planner

REPO_ROOT = Path(__file__).resolve().parents[2]


def make_marker(kind, scale=(1.0, 1.0, 1.0), ns='test', marker_id=1, frame='base_link',
                position=(0.0, 0.0, 0.0), orientation=(0.0, 0.0, 0.0, 1.0), points=()):
    """Return an ADD marker of ``kind`` with the given fields."""
    marker = Marker(ns=ns, id=marker_id, type=kind, action=Marker.ADD)
    marker.header.frame_id = frame
    marker.scale.x, marker.scale.y, marker.scale.z = scale
    marker.pose.position.x, marker.pose.position.y, marker.pose.position.z = position
    o = marker.pose.orientation
    o.x, o.y, o.z, o.w = orientation
    marker.points = [Point(x=float(p[0]), y=float(p[1]), z=float(p[2])) for p in points]
    return marker


def root_only(frame):
    """Resolve only the planning frame base_link (a FrameResolver without a robot)."""
    return np.eye(4) if frame == 'base_link' else None


def reached_plan(model):
    """Return (world, params, result) of a reached plan of the two-link arm around a ball."""
    params = PlannerParameters.from_yaml(str(REPO_ROOT / 'config' / 'two_link.yaml'))
    world = CollisionWorld(RobotGeometry(model), [Obstacle(
        'ball', 'sphere', pose_matrix((1.76, 1.33, 0.0)), radius=0.15)])
    result = Planner(world, params).plan(np.zeros(2), np.array([1.6, -0.6]))
    assert result.reached, result.message
    return world, params, result
