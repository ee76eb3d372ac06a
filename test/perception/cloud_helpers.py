# SPDX-License-Identifier: Apache-2.0
# Copyright 2026 The workspace_pf_planner authors
"""Real sensor_msgs/PointCloud2 messages for the perception tests."""

import numpy as np
from sensor_msgs.msg import PointCloud2, PointField


def cloud_message(points, frame_id='panda_link0', width=None, point_step=16,
                  offsets=(0, 4, 8), datatype=PointField.FLOAT32, big_endian=False,
                  row_padding=0, order=('x', 'y', 'z')):
    """Return a PointCloud2 of ``points`` (N, 3), organized when ``width`` < N.

    Fields are named by ``order`` at ``offsets``; an ``intensity`` field fills the rest of
    the point; rows are padded with ``row_padding`` bytes; missing points of the last row
    are NaN.
    """
    points = np.asarray(points, float)
    width = width or len(points)
    height = -(-len(points) // width) if len(points) else 1
    kind = '>' if big_endian else '<'
    kind += 'f4' if datatype == PointField.FLOAT32 else 'f8'
    size = np.dtype(kind).itemsize
    row_step = width * point_step + row_padding
    data = bytearray(height * row_step)
    grid = np.full((height * width, 3), np.nan)
    grid[:len(points)] = points
    for index, p in enumerate(grid):
        row, column = divmod(index, width)
        base = row * row_step + column * point_step
        for value, offset in zip(p, offsets):
            data[base + offset:base + offset + size] = np.array(value, kind).tobytes()
    message = PointCloud2()
    message.header.frame_id = frame_id
    message.height, message.width = height, width
    message.fields = [PointField(name=name, offset=offset, datatype=datatype, count=1)
                      for name, offset in zip(order, offsets)]
    last = max(offsets) + size
    if last + 4 <= point_step:
        message.fields.append(PointField(name='intensity', offset=last,
                                         datatype=PointField.FLOAT32, count=1))
    message.is_bigendian = big_endian
    message.point_step = point_step
    message.row_step = row_step
    message.is_dense = False
    message.data = bytes(data)
    return message


def robot_surface(model, T_links, count, seed=0):
    """Return ``count`` points sampled on the robot's link meshes posed at ``T_links``."""
    import trimesh
    from workspace_pf_planner.collision.shapes import load_mesh
    rng = np.random.default_rng(seed)
    meshes = [e for e in model.collision_elements if e.kind == 'mesh']
    points = []
    for element in meshes:
        vertices, faces = load_mesh(element.mesh_path, tuple(element.mesh_scale))
        sampled, _ = trimesh.sample.sample_surface(trimesh.Trimesh(vertices, faces),
                                                   count // len(meshes), seed=rng)
        T = T_links[model.link_index(element.link)] @ element.T_link_geometry
        points.append(sampled @ T[:3, :3].T + T[:3, 3])
    return np.vstack(points)
