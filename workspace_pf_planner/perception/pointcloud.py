# SPDX-License-Identifier: Apache-2.0
# Copyright 2026 The workspace_pf_planner authors
"""Read the xyz coordinates of a ``sensor_msgs/PointCloud2`` from its bytes, without copies.

The x, y and z fields are found by name, at any offset and point step, float32 or float64,
either byte order; organized clouds (height > 1) may pad their rows (``row_step``). Points
with a non-finite coordinate (a depth camera's holes) are skipped.
"""

from typing import Sequence, Tuple

import numpy as np

from ..exceptions import InputError

# sensor_msgs/PointField datatypes -> numpy type characters.
_DATATYPES = {1: 'i1', 2: 'u1', 3: 'i2', 4: 'u2', 5: 'i4', 6: 'u4', 7: 'f4', 8: 'f8'}
# A cloud larger than this is refused: beyond any camera, and a guard against a header
# that announces more points than memory holds.
MAX_POINTS = 4_000_000


class CloudFormatError(InputError):
    """A point cloud whose header and bytes do not describe xyz points."""


def cloud_xyz(cloud, max_points: int = MAX_POINTS) -> np.ndarray:
    """Return the finite points (N, 3) float32 of a PointCloud2, in the cloud's frame.

    Args:
        cloud: a ``sensor_msgs/PointCloud2`` (see ``cloud_fields``).
        max_points: refuse clouds announcing more points than this.

    Raises:
        CloudFormatError: see ``cloud_fields``.
    """
    x, y, z = cloud_fields(cloud, max_points)
    # Column by column: numpy's row reductions over (N, 3) are several times slower.
    finite = np.isfinite(x + y + z)
    every = bool(finite.all())
    points = np.empty((len(x) if every else int(np.count_nonzero(finite)), 3), np.float32)
    for column, values in enumerate((x, y, z)):
        points[:, column] = values if every else values[finite]
    return points


def cloud_fields(cloud, max_points: int = MAX_POINTS
                 ) -> Tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Return the x, y and z coordinates of every point of a PointCloud2, NaNs included.

    Views into the message's bytes where they can be (native byte order, unpadded rows):
    strided (N,) arrays of float32 or float64.

    Args:
        cloud: a ``sensor_msgs/PointCloud2`` (or anything with its attributes: ``fields``
            with ``name``, ``offset``, ``datatype``; ``height``, ``width``, ``point_step``,
            ``row_step``, ``is_bigendian``, ``data``).
        max_points: refuse clouds announcing more points than this.

    Raises:
        CloudFormatError: no x, y or z field, a field past the point step, an unsupported
            datatype, more points than ``max_points``, or fewer bytes than the header says.
    """
    height, width = int(cloud.height), int(cloud.width)
    point_step, row_step = int(cloud.point_step), int(cloud.row_step)
    if height < 0 or width < 0:
        raise CloudFormatError(f'point cloud has a negative size {height} x {width}')
    count = height * width
    if count > max_points:
        raise CloudFormatError(f'point cloud has {count} points, more than the {max_points} '
                               f'taken')
    dtype = _xyz_dtype(cloud.fields, point_step, bool(cloud.is_bigendian))
    if count == 0:
        empty = np.zeros(0, np.float32)
        return empty, empty, empty
    if height > 1 and row_step < width * point_step:
        raise CloudFormatError(f'point cloud row_step {row_step} is less than width {width} x '
                               f'point_step {point_step}')
    data = memoryview(cloud.data).cast('B')
    needed = (height - 1) * row_step + width * point_step
    if len(data) < needed:
        raise CloudFormatError(f'point cloud holds {len(data)} bytes, its header needs '
                               f'{needed} ({height} x {width} points)')
    if height == 1 or row_step == width * point_step:
        records = np.frombuffer(data, dtype=dtype, count=count)
    else:
        # Padded rows: each row's points, strided by row_step, copied once.
        records = np.lib.stride_tricks.as_strided(
            np.frombuffer(data, dtype=dtype, count=1), shape=(height, width),
            strides=(row_step, point_step)).reshape(-1)
    fields = tuple(records[name] for name in 'xyz')
    if dtype['x'].byteorder == '>' or dtype['x'].byteorder == '=' and cloud.is_bigendian:
        fields = tuple(f.astype(f.dtype.newbyteorder('=')) for f in fields)
    return fields


def _xyz_dtype(fields: Sequence, point_step: int, big_endian: bool) -> np.dtype:
    """Return a structured dtype reading x, y and z out of one point of ``point_step`` bytes."""
    if point_step <= 0:
        raise CloudFormatError(f'point cloud point_step must be positive, got {point_step}')
    by_name = {field.name: field for field in fields}
    missing = [name for name in 'xyz' if name not in by_name]
    if missing:
        raise CloudFormatError(f'point cloud has no field {missing} (fields: '
                               f'{sorted(by_name)})')
    order = '>' if big_endian else '<'
    names, formats, offsets = [], [], []
    for name in 'xyz':
        field = by_name[name]
        kind = _DATATYPES.get(int(field.datatype))
        if kind not in ('f4', 'f8'):
            raise CloudFormatError(f'point cloud field {name!r} has datatype '
                                   f'{field.datatype}; x, y, z must be FLOAT32 or FLOAT64')
        size = int(kind[1])
        if field.offset < 0 or field.offset + size > point_step:
            raise CloudFormatError(f'point cloud field {name!r} at offset {field.offset} '
                                   f'does not fit in point_step {point_step}')
        names.append(name)
        formats.append(order + kind)
        offsets.append(int(field.offset))
    return np.dtype({'names': names, 'formats': formats, 'offsets': offsets,
                     'itemsize': point_step})
