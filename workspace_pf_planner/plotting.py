# SPDX-License-Identifier: Apache-2.0
# Copyright 2026 The workspace_pf_planner authors
"""Pictures of a plan for the offline command's ``--plot``: matplotlib, Agg, imported lazily.

Planar robots (every link origin in the x-y plane, every planned joint turning about ±z or
sliding in the plane) are drawn from above: obstacle footprints, the arm at several instants
and the paths of the attractive control points. Other robots get two panels: joint positions
and clearance along the path.
"""

from typing import Sequence

import numpy as np

from .planning.control_points import attractive_control_points
from .planning.result import PlanResult

# Tolerance of the planarity test [m, or a unit-vector component].
_PLANAR_TOLERANCE = 1e-6
# Arm poses drawn along the path of a planar robot.
_SNAPSHOTS = 6


def is_planar(model, q: np.ndarray) -> bool:
    """True when a robot moves in the world x-y plane (a heuristic at configuration ``q``).

    Every link origin must lie at ``|z| < 1e-6``, every planned revolute joint must turn about
    ±z and every planned prismatic joint must slide in the x-y plane.
    """
    T = model.link_pose_array(q)
    if np.any(np.abs(T[:, 2, 3]) >= _PLANAR_TOLERANCE):
        return False
    J = model.points_jacobians(q, np.arange(len(model.link_names)), T[:, :3, 3])
    if np.any(np.abs(J[:, 2, :]) >= _PLANAR_TOLERANCE):
        return False  # Some joint moves a link origin out of the plane.
    for name in model.joint_names:
        link = model.link_index(model.child_link(name))
        index = model.joint_index(name)
        if model.is_prismatic(name):
            continue  # Its column is the axis: checked in the plane above.
        # A revolute joint about ±z leaves a point's z fixed and keeps the link's z axis.
        point = T[link, :3, :3] @ np.array([0.1, 0.1, 0.1]) + T[link, :3, 3]
        column = model.points_jacobians(q, np.array([link]), point[None])[0][:, index]
        if abs(column[2]) >= _PLANAR_TOLERANCE:
            return False
    return True


def _sample_path(result: PlanResult) -> np.ndarray:
    """The configurations drawn: the trajectory's when there is one, else the path's."""
    if result.trajectory is not None and len(result.trajectory.positions):
        return np.asarray(result.trajectory.positions)
    return np.asarray(result.path)


def _obstacle_patch(patches, obstacle, **style):
    T = obstacle.T_world_obstacle
    centre = T[:2, 3]
    if obstacle.kind == 'box':
        yaw = float(np.arctan2(T[1, 0], T[0, 0]))
        half = 0.5 * np.asarray(obstacle.size[:2])
        corner = centre - np.array([[np.cos(yaw), -np.sin(yaw)],
                                    [np.sin(yaw), np.cos(yaw)]]) @ half
        return patches.Rectangle(corner, obstacle.size[0], obstacle.size[1],
                                 angle=np.degrees(yaw), **style)
    if obstacle.kind in ('sphere', 'cylinder'):
        return patches.Circle(centre, obstacle.radius, **style)
    from .collision.shapes import load_mesh  # A mesh: its x-y bounding box, in the world frame.
    vertices, _ = load_mesh(obstacle.mesh_path, tuple(obstacle.mesh_scale))
    world = vertices @ T[:3, :3].T + T[:3, 3]
    low, high = world[:, :2].min(axis=0), world[:, :2].max(axis=0)
    return patches.Rectangle(low, *(high - low), **style)


def _link_boxes(model, T_links):
    """World x-y corners (4, 2) of the box collision elements of each link."""
    out = []
    for element in model.collision_elements:
        if element.kind != 'box':
            continue
        T = T_links[model.link_index(element.link)] @ element.T_link_geometry
        hx, hy = 0.5 * element.size[0], 0.5 * element.size[1]
        local = np.array([[-hx, -hy, 0], [hx, -hy, 0], [hx, hy, 0], [-hx, hy, 0]])
        out.append((local @ T[:3, :3].T + T[:3, 3])[:, :2])
    return out


def _plot_planar(plt, path_png, planner, result, goal, configurations):
    from matplotlib import patches
    model, world = planner.model, planner.world
    figure, axes = plt.subplots(figsize=(7, 7))
    for obstacle in world.obstacles:
        axes.add_patch(_obstacle_patch(patches, obstacle, facecolor='0.6', edgecolor='0.2',
                                       alpha=0.8))
        axes.annotate(obstacle.name, obstacle.T_world_obstacle[:2, 3], ha='center',
                      va='center', fontsize=8)
    points = attractive_control_points(model, planner.params)
    traces = np.array([points.positions(model.link_pose_array(q)) for q in configurations])
    for k in range(traces.shape[1]):
        axes.plot(traces[:, k, 0], traces[:, k, 1], '--', linewidth=1,
                  label=f'path of {model.link_names[points.links[k]]} point {k}')
    goal_points = points.positions(model.link_pose_array(goal))
    axes.plot(goal_points[:, 0], goal_points[:, 1], 'r*', markersize=10, label='goals')
    colours = plt.get_cmap('viridis')
    picks = np.unique(np.linspace(0, len(configurations) - 1, _SNAPSHOTS).astype(int))
    for rank, index in enumerate(picks):
        T = model.link_pose_array(configurations[index])
        colour = colours(rank / max(1, len(picks) - 1))
        for corners in _link_boxes(model, T):
            axes.fill(corners[:, 0], corners[:, 1], color=colour, alpha=0.25)
        chain = _chain_origins(model, T)
        axes.plot(chain[:, 0], chain[:, 1], 'o-', color=colour, markersize=3, linewidth=2)
    axes.set_aspect('equal')
    axes.autoscale_view()
    axes.grid(True, alpha=0.3)
    axes.set_xlabel('x [m]')
    axes.set_ylabel('y [m]')
    axes.set_title(f'{model.name}: {result.status} ({len(result.path)} waypoints)')
    axes.legend(loc='best', fontsize=7)
    figure.tight_layout()
    figure.savefig(path_png, dpi=100)
    plt.close(figure)


def _chain_origins(model, T_links) -> np.ndarray:
    """Link origins (L, 2) in tree order, a NaN between branches so lines do not jump.

    Links reached through a planned prismatic joint start a new line: a slide is not a bar.
    """
    parents = {}
    for parent, child in model.adjacent_link_pairs():
        parents[child] = parent
    for name in model.joint_names:
        if model.is_prismatic(name):
            parents.pop(model.child_link(name), None)
    rows, previous = [], None
    for name in model.link_names:
        index = model.link_index(name)
        if previous is not None and parents.get(name) != previous:
            rows.append([np.nan, np.nan])
            if name in parents:
                rows.append(T_links[model.link_index(parents[name]), :2, 3])
        rows.append(T_links[index, :2, 3])
        previous = name
    return np.array(rows)


def _plot_joint_panels(plt, path_png, planner, result, configurations, times: Sequence[float]):
    model, world = planner.model, planner.world
    figure, (top, bottom) = plt.subplots(2, 1, figsize=(8, 7), sharex=True)
    for k, name in enumerate(model.joint_names):
        top.plot(times, configurations[:, k], label=name)
    top.set_ylabel('joint position [rad or m]')
    top.legend(loc='best', fontsize=7, ncol=2)
    top.grid(True, alpha=0.3)
    top.set_title(f'{model.name}: {result.status}')
    if len(world.obstacles):
        clearance = [world.clearance(q, exact=True) for q in configurations]
        bottom.plot(times, clearance, 'k-')
        bottom.axhline(0.0, color='r', linewidth=1)
    else:
        bottom.text(0.5, 0.5, 'no obstacles', ha='center', va='center',
                    transform=bottom.transAxes)
    bottom.set_ylabel('clearance [m]')
    bottom.set_xlabel('time [s]' if result.trajectory is not None else 'path index')
    bottom.grid(True, alpha=0.3)
    figure.tight_layout()
    figure.savefig(path_png, dpi=100)
    plt.close(figure)


def plot_result(path_png: str, planner, result: PlanResult, goal: np.ndarray) -> None:
    """Draw a plan into a PNG file.

    Args:
        path_png: output file.
        planner: the Planner that produced ``result`` (its world, model and parameters).
        result: the plan result.
        goal: the goal configuration (n,).
    """
    import matplotlib
    matplotlib.use('Agg')
    import matplotlib.pyplot as plt
    configurations = _sample_path(result)
    if is_planar(planner.model, configurations[0]):
        _plot_planar(plt, path_png, planner, result, np.asarray(goal, float), configurations)
        return
    times = (result.trajectory.times if result.trajectory is not None
             else np.arange(len(configurations)))
    _plot_joint_panels(plt, path_png, planner, result, configurations, times)
