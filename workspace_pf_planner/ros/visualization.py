# SPDX-License-Identifier: Apache-2.0
# Copyright 2026 The workspace_pf_planner authors
"""The ~/markers array of a plan: obstacles, the end point's path, control points, forces."""

import math
import os
from typing import List, Optional, Sequence, Tuple

from builtin_interfaces.msg import Time as TimeMsg
from geometry_msgs.msg import Point, Vector3
import numpy as np
from std_msgs.msg import ColorRGBA, Header
from visualization_msgs.msg import Marker, MarkerArray

from ..collision.shapes import Obstacle
from ..planning.control_points import default_attractive_links
from ..planning.field import PotentialField
from ..kernels.potentials import attractive, repulsive
from .conversions import matrix_to_pose

_COLORS = {
    'obstacle': ColorRGBA(r=0.8, g=0.2, b=0.2, a=0.6),
    'path': ColorRGBA(r=0.1, g=0.7, b=0.2, a=1.0),
    'point': ColorRGBA(r=0.2, g=0.4, b=0.9, a=1.0),
    'attractive': ColorRGBA(r=0.1, g=0.8, b=0.1, a=1.0),
    'repulsive': ColorRGBA(r=0.9, g=0.5, b=0.1, a=1.0),
}


def obstacle_to_marker(obstacle: Obstacle, marker_id: int, frame_id: str,
                       ns: str = 'obstacles', stamp: Optional[TimeMsg] = None) -> Marker:
    """Return a Marker drawing an obstacle (``marker_to_obstacles`` inverted, for one shape)."""
    marker = Marker(ns=ns, id=int(marker_id), action=Marker.ADD)
    marker.header = Header(stamp=stamp or TimeMsg(), frame_id=frame_id)
    marker.pose = matrix_to_pose(obstacle.T_world_obstacle)
    marker.color = _COLORS['obstacle']
    if obstacle.kind == 'box':
        marker.type = Marker.CUBE
        marker.scale = Vector3(x=float(obstacle.size[0]), y=float(obstacle.size[1]),
                               z=float(obstacle.size[2]))
    elif obstacle.kind == 'sphere':
        marker.type = Marker.SPHERE
        d = 2.0 * float(obstacle.radius)
        marker.scale = Vector3(x=d, y=d, z=d)
    elif obstacle.kind == 'cylinder':
        marker.type = Marker.CYLINDER
        d = 2.0 * float(obstacle.radius)
        marker.scale = Vector3(x=d, y=d, z=float(obstacle.length))
    else:
        marker.type = Marker.MESH_RESOURCE
        marker.mesh_resource = 'file://' + os.path.abspath(obstacle.mesh_path)
        sx, sy, sz = (float(s) for s in obstacle.mesh_scale)
        marker.scale = Vector3(x=sx, y=sy, z=sz)
    marker.text = obstacle.name
    return marker


def obstacles_to_marker_array(obstacles: Sequence[Obstacle], frame_id: str, ns: str = '',
                              stamp: Optional[TimeMsg] = None) -> MarkerArray:
    """Return a MarkerArray of obstacles (ids 0..N-1 in one namespace)."""
    return MarkerArray(markers=[obstacle_to_marker(o, i, frame_id, ns or 'obstacles', stamp)
                                for i, o in enumerate(obstacles)])


def plan_markers(frame_id: str, obstacles: Sequence[Obstacle],
                 end_point_path: Optional[np.ndarray] = None,
                 control_points: Optional[np.ndarray] = None,
                 forces: Sequence[Tuple[np.ndarray, np.ndarray, str]] = (),
                 force_scale: float = 0.1, stamp: Optional[TimeMsg] = None) -> MarkerArray:
    """Return the ``~/markers`` array: obstacles, end-point path, control points, forces.

    Args:
        frame_id: the planning frame.
        obstacles: the obstacles as the planner saw them.
        end_point_path: (M, 3) positions of the end point along the trajectory [m].
        control_points: (P, 3) control point positions at the start [m].
        forces: (point (3,), force (3,), kind 'attractive' | 'repulsive') at the start.
        force_scale: arrow length per unit of force, capped at 0.5 m [m].
        stamp: header stamp.
    """
    header = Header(stamp=stamp or TimeMsg(), frame_id=frame_id)
    markers = [Marker(header=header, action=Marker.DELETEALL)]
    for i, obstacle in enumerate(obstacles):
        markers.append(obstacle_to_marker(obstacle, i, frame_id, 'obstacles', stamp))
    if end_point_path is not None and len(end_point_path) >= 2:
        strip = Marker(header=header, ns='path', id=0, type=Marker.LINE_STRIP,
                       action=Marker.ADD, color=_COLORS['path'])
        strip.pose.orientation.w = 1.0
        strip.scale.x = 0.01
        strip.points = [Point(x=float(p[0]), y=float(p[1]), z=float(p[2]))
                        for p in end_point_path]
        markers.append(strip)
    if control_points is not None and len(control_points):
        spheres = Marker(header=header, ns='control_points', id=0, type=Marker.SPHERE_LIST,
                         action=Marker.ADD, color=_COLORS['point'])
        spheres.pose.orientation.w = 1.0
        spheres.scale = Vector3(x=0.03, y=0.03, z=0.03)
        spheres.points = [Point(x=float(p[0]), y=float(p[1]), z=float(p[2]))
                          for p in control_points]
        markers.append(spheres)
    for k, (point, force, kind) in enumerate(forces):
        norm = float(np.linalg.norm(force))
        if not norm > 0 or not math.isfinite(norm):
            continue
        tip = np.asarray(point) + np.asarray(force) / norm * min(force_scale * norm, 0.5)
        arrow = Marker(header=header, ns='forces', id=k, type=Marker.ARROW, action=Marker.ADD,
                       color=_COLORS.get(kind, _COLORS['point']))
        arrow.pose.orientation.w = 1.0
        arrow.scale = Vector3(x=0.01, y=0.02, z=0.03)  # shaft, head diameters; head length
        arrow.points = [Point(x=float(point[0]), y=float(point[1]), z=float(point[2])),
                        Point(x=float(tip[0]), y=float(tip[1]), z=float(tip[2]))]
        markers.append(arrow)
    return MarkerArray(markers=markers)


def start_forces(world, params, start: np.ndarray, goal: np.ndarray
                 ) -> Tuple[np.ndarray, List[Tuple[np.ndarray, np.ndarray, str]]]:
    """Return the control points and their workspace forces at the start, for drawing.

    The field's own control points, goals, ρ0 and η, pushed through the core's force laws
    (``potentials``): the attractive points' forces and each link's floating repulsive force.

    Returns:
        Attractive point positions (P, 3) and (point, force, kind) triples.
    """
    field_ = PotentialField(world, params, goal)
    T = world.model.link_pose_array(start)
    points = field_.attractive_points
    p_att = points.positions(T)
    _, F_att = attractive(p_att - field_.goal_positions, points.gains, params.switch_distance)
    forces = [(p, f, 'attractive') for p, f in zip(p_att, F_att)]
    if params.floating_repulsive and len(world.obstacles):
        for prox in world.obstacle_proximities(start, field_.influence):
            direction = prox.p_world_link - prox.p_world_other
            norm = np.linalg.norm(direction)
            if not norm > 1e-9:
                continue
            _, F = repulsive(np.array([prox.distance]), (direction / norm)[None],
                             np.array([field_.obstacle_gain[prox.other]]),
                             np.array([field_.influence[prox.other]]))
            forces.append((prox.p_world_link, F[0], 'repulsive'))
    return p_att, forces


def end_point_path(model, params, positions: np.ndarray) -> np.ndarray:
    """Return the positions (M, 3) of the drawn end point (the last attractive link) [m]."""
    link = (params.attractive_links or default_attractive_links(model) or
            [model.link_names[-1]])[-1]
    index = model.link_index(link)
    return np.array([model.link_pose_array(q)[index, :3, 3] for q in positions])


def result_markers(world, params, start: np.ndarray, goal: np.ndarray, result,
                   stamp: Optional[TimeMsg] = None) -> MarkerArray:
    """Return the ``~/markers`` array of one plan: its path, and the forces at its start."""
    positions = result.trajectory.positions if result.trajectory is not None else result.path
    path = end_point_path(world.model, params, positions)
    points, forces = start_forces(world, params, start, goal)
    return plan_markers(world.model.root_link, world.obstacles, path, points, forces,
                        stamp=stamp)
