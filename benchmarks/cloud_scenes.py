# SPDX-License-Identifier: Apache-2.0
# Copyright 2026 The workspace_pf_planner authors
"""Scene files as a depth camera would see them: sampled surfaces, viewpoints, noise.

The boxes' and cylinders' surfaces are sampled on a grid of ``spacing``; from each viewpoint
only the samples that face it and are nearest along their ray (a depth buffer of one pixel
per ``pixel_angle``), or within ``depth_tolerance`` behind the nearest (the rest of the same
surface in that pixel), are seen; Gaussian noise is added along every coordinate.

A pixel is one sample wide at the nearest surface; a farther surface's pixel holds several
of its samples, which a camera of finer pixels would all see: without the tolerance its
cloud thins with distance (a MotionBenchMaker scene gives 50k-85k points, a 1 cm tolerance
120k-250k).
"""

import math

import numpy as np

from workspace_pf_planner.model.transforms import pose_matrix


def _grid(low, high, spacing):
    count = max(1, int(math.ceil((high - low) / spacing)))
    return low + (np.arange(count) + 0.5) * (high - low) / count


def box_surface(size, spacing):
    """Return samples (N, 3) and outward normals (N, 3) of a box centred at the origin."""
    half = 0.5 * np.asarray(size, float)
    points, normals = [], []
    for axis in range(3):
        u, v = [a for a in range(3) if a != axis]
        gu = _grid(-half[u], half[u], spacing)
        gv = _grid(-half[v], half[v], spacing)
        U, V = np.meshgrid(gu, gv, indexing='ij')
        for sign in (-1.0, 1.0):
            face = np.zeros((U.size, 3))
            face[:, u], face[:, v], face[:, axis] = U.ravel(), V.ravel(), sign * half[axis]
            normal = np.zeros((U.size, 3))
            normal[:, axis] = sign
            points.append(face)
            normals.append(normal)
    return np.vstack(points), np.vstack(normals)


def cylinder_surface(radius, length, spacing):
    """Return samples and outward normals of a cylinder about z centred at the origin."""
    angles = _grid(0.0, 2.0 * math.pi, spacing / radius)
    heights = _grid(-0.5 * length, 0.5 * length, spacing)
    A, H = np.meshgrid(angles, heights, indexing='ij')
    side = np.stack([radius * np.cos(A.ravel()), radius * np.sin(A.ravel()), H.ravel()], 1)
    side_normals = side * [1.0 / radius, 1.0 / radius, 0.0]
    g = _grid(-radius, radius, spacing)
    X, Y = np.meshgrid(g, g, indexing='ij')
    inside = X ** 2 + Y ** 2 <= radius ** 2
    disk = np.stack([X[inside], Y[inside]], 1)
    caps, cap_normals = [], []
    for sign in (-1.0, 1.0):
        caps.append(np.hstack([disk, np.full((len(disk), 1), sign * 0.5 * length)]))
        cap_normals.append(np.tile([0.0, 0.0, sign], (len(disk), 1)))
    return np.vstack([side] + caps), np.vstack([side_normals] + cap_normals)


def scene_surfaces(doc, spacing):
    """Return the samples and normals of every box and cylinder of a scene document."""
    points, normals = [], []
    for obstacle in doc.get('obstacles') or []:
        if obstacle['type'] == 'box':
            p, n = box_surface(obstacle['size'], spacing)
        elif obstacle['type'] == 'cylinder':
            p, n = cylinder_surface(obstacle['radius'], obstacle['length'], spacing)
        else:
            continue
        T = pose_matrix(obstacle['position'], obstacle.get('orientation', [0, 0, 0, 1]))
        points.append(p @ T[:3, :3].T + T[:3, 3])
        normals.append(n @ T[:3, :3].T)
    return np.vstack(points), np.vstack(normals)


def camera_view(points, normals, viewpoint, pixel_angle, depth_tolerance=0.0):
    """Return the samples a camera at ``viewpoint`` sees: facing it, nearest per pixel.

    With a ``depth_tolerance`` [m], every sample of a pixel at most that much behind its
    nearest one is seen too: the same surface, which a pixel wider than the samples' spacing
    (a far surface) would otherwise thin out; what lies farther behind stays hidden.
    """
    ray = points - viewpoint
    distance = np.linalg.norm(ray, axis=1)
    facing = np.einsum('ij,ij->i', ray, normals) < 0.0
    ray, distance, index = ray[facing], distance[facing], np.flatnonzero(facing)
    azimuth = np.arctan2(ray[:, 1], ray[:, 0])
    elevation = np.arcsin(np.clip(ray[:, 2] / distance, -1.0, 1.0))
    columns = int(math.ceil(2.0 * math.pi / pixel_angle)) + 1
    pixel = (np.floor((elevation + 0.5 * math.pi) / pixel_angle).astype(np.int64) * columns
             + np.floor((azimuth + math.pi) / pixel_angle).astype(np.int64))
    order = np.lexsort((distance, pixel))
    first = np.r_[True, pixel[order][1:] != pixel[order][:-1]]
    if depth_tolerance > 0.0:
        nearest = distance[order][np.maximum.accumulate(
            np.where(first, np.arange(len(order)), 0))]
        first |= distance[order] - nearest <= depth_tolerance
    return index[order[first]]


def scene_cloud(doc, viewpoints, spacing=0.005, noise=0.002, pixel_angle=None, seed=0,
                depth_tolerance=0.0):
    """Return the cloud (N, 3) float32 that cameras at ``viewpoints`` take of a scene."""
    points, normals = scene_surfaces(doc, spacing)
    rng = np.random.default_rng(seed)
    seen = []
    for viewpoint in viewpoints:
        viewpoint = np.asarray(viewpoint, float)
        # One pixel per sample at the nearest surfaces: the camera does not undersample them.
        angle = pixel_angle or spacing / max(0.3, float(
            np.min(np.linalg.norm(points - viewpoint, axis=1))))
        seen.append(points[camera_view(points, normals, viewpoint, angle, depth_tolerance)])
    cloud = np.vstack(seen)
    cloud += rng.normal(0.0, noise, cloud.shape)
    return cloud.astype(np.float32)


def pointcloud2(points, frame_id='panda_link0', organized_width=None, nan_fraction=0.0,
                seed=0):
    """Return a sensor_msgs/PointCloud2 of points (x y z float32, 16-byte points).

    With ``organized_width`` the cloud is organized (height x width, padded with NaN
    points); ``nan_fraction`` of the points are replaced by NaNs, as a camera's holes.
    """
    from sensor_msgs.msg import PointCloud2, PointField
    points = np.asarray(points, np.float32)
    rng = np.random.default_rng(seed)
    if nan_fraction:
        points = points.copy()
        points[rng.random(len(points)) < nan_fraction] = np.nan
    width = organized_width or len(points)
    height = int(math.ceil(len(points) / width)) if width else 1
    record = np.full((height * width, 4), np.nan, np.float32)
    record[:len(points), :3] = points
    record[:, 3] = 1.0
    message = PointCloud2()
    message.header.frame_id = frame_id
    message.height, message.width = height, width
    message.fields = [PointField(name=n, offset=4 * i, datatype=PointField.FLOAT32, count=1)
                      for i, n in enumerate(('x', 'y', 'z', 'intensity'))]
    message.is_bigendian = False
    message.point_step = 16
    message.row_step = 16 * width
    message.is_dense = not nan_fraction and height * width == len(points)
    message.data = record.tobytes()
    return message


def robot_surface(model, T_links, spacing):
    """Return points on the robot's link meshes posed at ``T_links``, about ``spacing`` apart.

    The camera sees the arm too; the self filter must take it out.
    """
    import trimesh
    from workspace_pf_planner.collision.shapes import load_mesh
    rng = np.random.default_rng(0)
    points = []
    for element in model.collision_elements:
        if element.kind != 'mesh':
            continue
        vertices, faces = load_mesh(element.mesh_path, tuple(element.mesh_scale))
        mesh = trimesh.Trimesh(vertices, faces, process=False)
        # Half the surface faces a camera.
        count = max(1, int(0.5 * mesh.area / spacing ** 2))
        sampled, _ = trimesh.sample.sample_surface(mesh, count, seed=rng)
        T = T_links[model.link_index(element.link)] @ element.T_link_geometry
        points.append(sampled @ T[:3, :3].T + T[:3, 3])
    return np.vstack(points).astype(np.float32)
