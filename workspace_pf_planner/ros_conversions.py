# SPDX-License-Identifier: Apache-2.0
# Copyright 2026 The workspace_pf_planner authors
"""ROS messages to and from the planner's core types.

Besides the node, this is the only module that imports message types. Everything here is plain
Python over message objects: no node, no executor, so it is tested without ``rclpy.init``.

Marker conventions (as RViz draws them):

- ``CUBE``: ``scale`` is the full size; ``CUBE_LIST``: one box of ``scale`` per point.
- ``SPHERE``: ``scale`` holds diameters. A non-uniform scale (an ellipsoid) becomes the sphere
  of the largest half-axis, which contains the ellipsoid: the planner stays conservative.
  ``SPHERE_LIST``: one such sphere per point. ``POINTS``: one sphere of diameter
  ``max(scale.x, scale.y)`` per point (RViz ignores ``scale.z`` for points).
- ``CYLINDER``: ``scale.x`` and ``scale.y`` are diameters (the larger one is used, again
  containing the elliptic cylinder), ``scale.z`` the height along the local z axis.
- ``MESH_RESOURCE``: ``package://`` or ``file://`` resources only, scaled by ``scale``.
- ``TRIANGLE_LIST``: ``points`` in threes, scaled by ``scale``, written once to a binary STL in
  a cache directory keyed by the content's hash, then used as a mesh obstacle.
- Points of list markers are in the marker's pose frame, like RViz draws them.
- ``ADD`` (= ``MODIFY``) replaces the entry ``(ns, id)``; ``DELETE`` removes it;
  ``DELETEALL`` removes every entry of ``ns``, or every entry when ``ns`` is empty.
- ``lifetime`` of zero means forever; otherwise the entry expires that long after it arrived.
- ``header.frame_id`` must be the planning frame (the URDF root link) or a robot link; a link
  frame is placed by forward kinematics at the joint state current when the marker arrived
  (or, for markers that arrive before the robot, when the next plan starts).

Obstacle names are ``ns/id`` and, for list markers, ``ns/id/k`` for the k-th point; these are
the names that ``influence_override_names`` refers to.
"""

import hashlib
import math
import os
import tempfile
from typing import Callable, Dict, List, Mapping, NamedTuple, Optional, Sequence, Tuple

from builtin_interfaces.msg import Duration as DurationMsg
from builtin_interfaces.msg import Time as TimeMsg
from diagnostic_msgs.msg import DiagnosticStatus, KeyValue
from geometry_msgs.msg import Point, Pose, Vector3
import numpy as np
from std_msgs.msg import ColorRGBA, Header
from trajectory_msgs.msg import JointTrajectory, JointTrajectoryPoint
from visualization_msgs.msg import Marker, MarkerArray

from .exceptions import InputError
from .geometry import load_mesh, Obstacle, pose_matrix
from .resources import resolve_uri

# Markers whose shapes are obstacles; everything else is refused with its type's name.
MARKER_TYPE_NAMES = {
    Marker.ARROW: 'ARROW', Marker.CUBE: 'CUBE', Marker.SPHERE: 'SPHERE',
    Marker.CYLINDER: 'CYLINDER', Marker.LINE_STRIP: 'LINE_STRIP', Marker.LINE_LIST: 'LINE_LIST',
    Marker.CUBE_LIST: 'CUBE_LIST', Marker.SPHERE_LIST: 'SPHERE_LIST', Marker.POINTS: 'POINTS',
    Marker.TEXT_VIEW_FACING: 'TEXT_VIEW_FACING', Marker.MESH_RESOURCE: 'MESH_RESOURCE',
    Marker.TRIANGLE_LIST: 'TRIANGLE_LIST',
}
OBSTACLE_MARKER_TYPES = (Marker.CUBE, Marker.SPHERE, Marker.CYLINDER, Marker.CUBE_LIST,
                         Marker.SPHERE_LIST, Marker.POINTS, Marker.MESH_RESOURCE,
                         Marker.TRIANGLE_LIST)
# Upper bounds that keep one message from exhausting the planner [count].
MAX_LIST_POINTS = 10000
MAX_JOINTS = 1000
MAX_TRIANGLES = 200000
# Default bound of a MESH_RESOURCE file [bytes].
MAX_MESH_FILE_SIZE = 20 * 1024 * 1024

# Diagnostic levels per final goal state.
LEVEL_OK, LEVEL_WARN, LEVEL_ERROR = DiagnosticStatus.OK, DiagnosticStatus.WARN, \
    DiagnosticStatus.ERROR


class MeshLimits(NamedTuple):
    """What a marker may name as a mesh: size, triangles and where the file may lie.

    ``allowed_directories`` empty (the default) refuses ``file://`` meshes and takes
    ``package://`` meshes only from the ament index and the package paths; otherwise the
    mesh file (symbolic links resolved) of either scheme must lie below one of them.
    """

    max_file_size: int = MAX_MESH_FILE_SIZE  # [bytes]
    max_triangles: int = MAX_TRIANGLES  # [count], also bounds TRIANGLE_LIST markers
    allowed_directories: Tuple[str, ...] = ()


class MarkerError(NamedTuple):
    """Why a marker was refused: a short cause (for rate-limited logs) and the words."""

    cause: str
    message: str


# --- time -------------------------------------------------------------------------------

def duration_to_seconds(duration: DurationMsg) -> float:
    """Seconds of a builtin_interfaces Duration."""
    return float(duration.sec) + 1e-9 * float(duration.nanosec)


def seconds_to_duration(seconds: float) -> DurationMsg:
    """A builtin_interfaces Duration of ``seconds`` (>= 0), rounded to the nanosecond."""
    total = int(round(float(seconds) * 1e9))
    if total < 0:
        raise InputError(f'a duration must not be negative, got {seconds} s')
    return DurationMsg(sec=total // 1_000_000_000, nanosec=total % 1_000_000_000)


# --- joint states and goals ---------------------------------------------------------------

def joint_state_positions(msg, what: str = 'joint state') -> Dict[str, float]:
    """Named positions of a sensor_msgs/JointState.

    Raises:
        InputError: names and positions of different lengths, more than ``MAX_JOINTS``
            names, an empty or repeated name, or a non-finite position.
    """
    names, positions = list(msg.name), list(msg.position)
    if len(names) > MAX_JOINTS:
        raise InputError(f'{what} names {len(names)} joints; at most {MAX_JOINTS} are accepted')
    if len(names) != len(positions):
        raise InputError(f'{what} has {len(names)} names but {len(positions)} positions')
    if any(not isinstance(n, str) or not n for n in names):
        raise InputError(f'{what} has an empty joint name')
    if len(set(names)) != len(names):
        repeated = sorted({n for n in names if names.count(n) > 1})
        raise InputError(f'{what} names joints more than once: {repeated}')
    bad = [n for n, p in zip(names, positions) if not math.isfinite(p)]
    if bad:
        raise InputError(f'{what} has non-finite positions for {bad}')
    return {n: float(p) for n, p in zip(names, positions)}


def merge_joint_state(current: Mapping[str, float], msg) -> Dict[str, float]:
    """The current named positions updated by a (possibly partial) JointState message.

    The whole message is refused when any part of it is invalid; ``current`` is not changed.
    """
    merged = dict(current)
    merged.update(joint_state_positions(msg))
    return merged


def goal_configuration(positions: Mapping[str, float], joint_names: Sequence[str],
                       movable_names: Sequence[str] = ()) -> np.ndarray:
    """The planned-joint vector of a goal given as named positions.

    Args:
        positions: goal positions by name (from ``joint_state_positions``).
        joint_names: the planned joints, in order.
        movable_names: every movable joint of the robot (for a clearer message).

    Raises:
        InputError: a name that is not a planned joint, or a planned joint without a value.
    """
    unknown = [n for n in positions if n not in joint_names]
    if unknown:
        held = [n for n in unknown if n in movable_names]
        detail = f' ({held} are joints of the robot that are not planned)' if held else ''
        raise InputError(f'goal names unknown joints {unknown}{detail}; planned joints are '
                         f'{list(joint_names)}')
    missing = [n for n in joint_names if n not in positions]
    if missing:
        raise InputError(f'goal has no position for planned joints {missing}')
    return np.array([positions[n] for n in joint_names], dtype=float)


# --- markers to obstacles ---------------------------------------------------------------

def pose_to_matrix(pose: Pose) -> np.ndarray:
    """T (4, 4) of a geometry_msgs/Pose; an all-zero quaternion counts as identity.

    RViz treats the zero quaternion (the message default) as identity, and so do we.

    Raises:
        InputError: non-finite numbers.
    """
    q = pose.orientation
    quat = (q.x, q.y, q.z, q.w)
    if all(c == 0.0 for c in quat):
        quat = (0.0, 0.0, 0.0, 1.0)
    p = pose.position
    return pose_matrix((p.x, p.y, p.z), quat)


def _scale(marker: Marker) -> Tuple[float, float, float]:
    s = marker.scale
    values = (float(s.x), float(s.y), float(s.z))
    return values


def _require_positive(name: str, what: str, values: Sequence[float]) -> None:
    if not all(math.isfinite(v) and v > 0 for v in values):
        raise InputError(f'marker {name!r}: {what} must be positive and finite, got '
                         f'{list(values)}')


def _points(marker: Marker, name: str) -> np.ndarray:
    if len(marker.points) > MAX_LIST_POINTS:
        raise InputError(f'marker {name!r} has {len(marker.points)} points; at most '
                         f'{MAX_LIST_POINTS} are accepted')
    points = np.array([(p.x, p.y, p.z) for p in marker.points], dtype=float).reshape(-1, 3)
    if not np.all(np.isfinite(points)):
        raise InputError(f'marker {name!r} has non-finite points')
    return points


def marker_name(marker: Marker) -> str:
    """The obstacle name of a marker: ``ns/id``."""
    return f'{marker.ns}/{marker.id}'


def write_triangle_stl(vertices: np.ndarray, cache_dir: str) -> str:
    """Write triangles (3T, 3) as a binary STL named by their hash; returns the path.

    Equal triangle lists share one file, so a marker republished at a high rate costs one
    write (and one cached mesh load).
    """
    vertices = np.ascontiguousarray(vertices, dtype='<f4').reshape(-1, 3, 3)
    digest = hashlib.sha256(vertices.tobytes()).hexdigest()[:32]
    path = os.path.join(cache_dir, f'triangles_{digest}.stl')
    if os.path.isfile(path):
        return path
    e1 = vertices[:, 1] - vertices[:, 0]
    e2 = vertices[:, 2] - vertices[:, 0]
    normals = np.cross(e1, e2)
    lengths = np.linalg.norm(normals, axis=1, keepdims=True)
    normals = np.where(lengths > 0, normals / np.where(lengths > 0, lengths, 1.0), 0.0)
    record = np.dtype([('normal', '<f4', 3), ('v', '<f4', (3, 3)), ('attr', '<u2')])
    data = np.zeros(len(vertices), dtype=record)
    data['normal'] = normals
    data['v'] = vertices
    os.makedirs(cache_dir, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=cache_dir, suffix='.stl.tmp')
    with os.fdopen(fd, 'wb') as stream:
        stream.write(b'workspace_pf_planner TRIANGLE_LIST'.ljust(80, b' '))
        stream.write(np.uint32(len(vertices)).tobytes())
        stream.write(data.tobytes())
    os.replace(tmp, path)  # Atomic: a concurrent reader never sees half a file.
    return path


def _below(path: str, directory: str) -> bool:
    directory = os.path.realpath(os.path.expanduser(directory))
    return os.path.commonpath([path, directory]) == directory


def resolve_marker_mesh(uri: str, name: str, package_paths: Sequence[str] = (),
                        limits: MeshLimits = MeshLimits()) -> str:
    """The checked file of a marker's ``mesh_resource``.

    Raises:
        InputError: another scheme than ``package://`` / ``file://``, a ``..`` segment, a
            ``file://`` URI while no directories are allowed, a file outside the allowed
            directories, a missing file, or one larger than ``limits.max_file_size``.
    """
    if not uri.startswith(('package://', 'file://')):
        raise InputError(f'marker {name!r}: mesh_resource {uri!r} must be a package:// or '
                         f'file:// URI')
    if '..' in uri.split('://', 1)[1].split('/'):
        raise InputError(f'marker {name!r}: mesh_resource {uri!r} must not contain ..')
    if uri.startswith('file://') and not limits.allowed_directories:
        raise InputError(f'marker {name!r}: file:// mesh {uri!r} refused: no directories are '
                         f'allowed (set mesh_allowed_directories)')
    path = os.path.realpath(resolve_uri(uri, package_paths))
    if limits.allowed_directories and not any(_below(path, d)
                                              for d in limits.allowed_directories):
        raise InputError(f'marker {name!r}: mesh {uri!r} ({path}) is outside the allowed '
                         f'directories {list(limits.allowed_directories)}')
    try:
        size = os.path.getsize(path)
    except OSError as error:
        raise InputError(f'marker {name!r}: mesh {uri!r} cannot be read: {error}') from error
    if size > limits.max_file_size:
        raise InputError(f'marker {name!r}: mesh {uri!r} is {size} bytes; at most '
                         f'{limits.max_file_size} are accepted (mesh_max_file_size)')
    return path


def marker_to_obstacles(marker: Marker, package_paths: Sequence[str] = (),
                        cache_dir: Optional[str] = None,
                        limits: MeshLimits = MeshLimits()) -> List[Obstacle]:
    """The obstacles a marker describes, posed in the marker's header frame.

    Args:
        marker: an ADD/MODIFY marker of one of ``OBSTACLE_MARKER_TYPES``.
        package_paths: directories for ``package://`` resources.
        cache_dir: where TRIANGLE_LIST meshes are written (default: a per-user temp dir).
        limits: bounds and allowed places of mesh resources.

    Raises:
        InputError: an unsupported type, bad scale, bad pose, bad points, or a mesh resource
            that cannot be used (ResourceError).
    """
    name = marker_name(marker)
    kind = marker.type
    if kind not in OBSTACLE_MARKER_TYPES:
        type_name = MARKER_TYPE_NAMES.get(kind, f'unknown type {kind}')
        raise InputError(f'marker {name!r}: type {type_name} is not an obstacle shape '
                         f'(supported: CUBE, SPHERE, CYLINDER, MESH_RESOURCE, TRIANGLE_LIST, '
                         f'CUBE_LIST, SPHERE_LIST, POINTS)')
    T_frame_marker = pose_to_matrix(marker.pose)
    sx, sy, sz = _scale(marker)
    if kind == Marker.CUBE:
        _require_positive(name, 'scale', (sx, sy, sz))
        return [Obstacle(name, 'box', T_frame_marker, size=(sx, sy, sz))]
    if kind == Marker.SPHERE:
        _require_positive(name, 'scale', (sx, sy, sz))
        return [Obstacle(name, 'sphere', T_frame_marker, radius=0.5 * max(sx, sy, sz))]
    if kind == Marker.CYLINDER:
        _require_positive(name, 'scale', (sx, sy, sz))
        return [Obstacle(name, 'cylinder', T_frame_marker, radius=0.5 * max(sx, sy),
                         length=sz)]
    if kind == Marker.MESH_RESOURCE:
        _require_positive(name, 'scale', (sx, sy, sz))
        path = resolve_marker_mesh(marker.mesh_resource, name, package_paths, limits)
        vertices, faces = load_mesh(path, (sx, sy, sz))  # Unreadable meshes fail now.
        if len(faces) > limits.max_triangles:
            raise InputError(f'marker {name!r}: mesh {marker.mesh_resource!r} has '
                             f'{len(faces)} triangles; at most {limits.max_triangles} are '
                             f'accepted (mesh_max_triangles)')
        return [Obstacle(name, 'mesh', T_frame_marker, mesh_path=path, mesh_scale=(sx, sy, sz))]
    points = _points(marker, name)
    if kind == Marker.TRIANGLE_LIST:
        if len(points) == 0 or len(points) % 3:
            raise InputError(f'marker {name!r}: a TRIANGLE_LIST needs a positive multiple of 3 '
                             f'points, got {len(points)}')
        if len(points) // 3 > limits.max_triangles:
            raise InputError(f'marker {name!r}: {len(points) // 3} triangles; at most '
                             f'{limits.max_triangles} are accepted (mesh_max_triangles)')
        _require_positive(name, 'scale', (sx, sy, sz))
        directory = cache_dir or os.path.join(tempfile.gettempdir(),
                                              f'workspace_pf_planner_{os.getuid()}')
        path = write_triangle_stl(points, directory)
        return [Obstacle(name, 'mesh', T_frame_marker, mesh_path=path,
                         mesh_scale=(sx, sy, sz))]
    if len(points) == 0:
        raise InputError(f'marker {name!r}: a {MARKER_TYPE_NAMES[kind]} without points')
    obstacles = []
    for k, p in enumerate(points):
        T = T_frame_marker.copy()
        T[:3, 3] = T_frame_marker[:3, :3] @ p + T_frame_marker[:3, 3]
        item = f'{name}/{k}'
        if kind == Marker.CUBE_LIST:
            _require_positive(name, 'scale', (sx, sy, sz))
            obstacles.append(Obstacle(item, 'box', T, size=(sx, sy, sz)))
        elif kind == Marker.SPHERE_LIST:
            _require_positive(name, 'scale', (sx, sy, sz))
            obstacles.append(Obstacle(item, 'sphere', T, radius=0.5 * max(sx, sy, sz)))
        else:  # POINTS
            _require_positive(name, 'scale.x and scale.y', (sx, sy))
            obstacles.append(Obstacle(item, 'sphere', T, radius=0.5 * max(sx, sy)))
    return obstacles


def place_obstacle(obstacle: Obstacle, T_world_frame: np.ndarray) -> Obstacle:
    """The obstacle moved from its marker frame into the planning frame."""
    return Obstacle(obstacle.name, obstacle.kind, T_world_frame @ obstacle.T_world_obstacle,
                    obstacle.size, obstacle.radius, obstacle.length, obstacle.mesh_path,
                    obstacle.mesh_scale)


class _Entry(NamedTuple):
    frame_id: str
    local: Tuple[Obstacle, ...]  # in the marker frame
    expires: float  # [s] on the store's clock; inf: never
    placed: Optional[Tuple[Obstacle, ...]]  # in the planning frame, once the frame is known
    source: tuple = ()  # the marker's shape fields (marker_content), to spot a repeat


def marker_content(marker: Marker) -> tuple:
    """The fields of a marker that make its obstacles (not its stamp, colour or lifetime)."""
    p, o, s = marker.pose.position, marker.pose.orientation, marker.scale
    return (marker.type, marker.header.frame_id, p.x, p.y, p.z, o.x, o.y, o.z, o.w, s.x, s.y,
            s.z, marker.mesh_resource, tuple((q.x, q.y, q.z) for q in marker.points))


# Resolves a frame id to T_world_frame (4, 4); None while it cannot yet be known (no robot
# or no joint state); raises InputError for a frame that is not the robot's.
FrameResolver = Callable[[str], Optional[np.ndarray]]


class ObstacleStore:
    """The obstacles received as markers, keyed by (ns, id), with lifetimes and frames.

    Not thread-safe: the node calls it under its own lock.
    """

    def __init__(self, package_paths: Sequence[str] = (), cache_dir: Optional[str] = None,
                 limits: MeshLimits = MeshLimits()):
        """Start empty; ``package_paths`` resolve ``package://`` mesh resources."""
        self.package_paths = tuple(package_paths)
        self.cache_dir = cache_dir
        self.limits = limits
        self._entries: Dict[Tuple[str, int], _Entry] = {}
        self._owners: Dict[str, Tuple[str, int]] = {}  # obstacle name -> its entry's key
        self._root: Optional[str] = None  # the planning frame, as the last resolver told

    def __len__(self) -> int:
        """Number of marker entries (a list marker is one entry)."""
        return len(self._entries)

    def apply(self, marker: Marker, now: float, resolve: FrameResolver) -> Optional[MarkerError]:
        """Apply one marker's action at time ``now`` [s]; returns why it was refused, if so.

        A refused ADD leaves the previous entry of its (ns, id) untouched.
        """
        key = (marker.ns, int(marker.id))
        action = marker.action
        self._root = self._root_of(resolve)
        if action == Marker.DELETE:
            self._remove(key)
            return None
        if action == Marker.DELETEALL:
            if marker.ns:
                for k in [k for k in self._entries if k[0] == marker.ns]:
                    self._remove(k)
            else:
                self._entries.clear()
                self._owners.clear()
            return None
        if action != Marker.ADD:
            return MarkerError('action', f'marker {marker_name(marker)!r}: unknown action '
                                         f'{action} (use ADD/MODIFY 0, DELETE 2, DELETEALL 3)')
        frame = marker.header.frame_id.lstrip('/')
        if not frame:
            return MarkerError('frame', f'marker {marker_name(marker)!r} has no '
                                        f'header.frame_id; use the planning frame or a link')
        lifetime = duration_to_seconds(marker.lifetime)
        expires = now + lifetime if lifetime > 0 else math.inf
        source = marker_content(marker)
        previous = self._entries.get(key)
        if previous is not None and previous.source == source and previous.placed is not None \
                and frame == self._root_of(resolve):
            # A repeat in the planning frame: same obstacles, only the lifetime restarts.
            self._entries[key] = previous._replace(expires=expires)
            return None
        try:
            local = tuple(marker_to_obstacles(marker, self.package_paths, self.cache_dir,
                                              self.limits))
        except InputError as error:
            cause = 'type' if marker.type not in OBSTACLE_MARKER_TYPES else 'shape'
            return MarkerError(cause, str(error))
        clash = [o.name for o in local if self._owners.get(o.name, key) != key]
        if clash:
            other = self._owners[clash[0]]
            return MarkerError('name', f'marker {marker_name(marker)!r}: obstacle name '
                                       f'{clash[0]!r} is already taken by marker '
                                       f'{other[0]}/{other[1]}; use another ns or id')
        entry = _Entry(frame, local, expires, None, source)
        try:
            entry = self._place(entry, resolve)
        except InputError as error:
            return MarkerError('frame', f'marker {marker_name(marker)!r}: {error}')
        self._remove(key)
        self._entries[key] = entry
        self._owners.update((o.name, key) for o in local)
        return None

    def repeatable(self, markers: Sequence[Marker]) -> Optional[Tuple]:
        """Keys and lifetimes to refresh when these markers come again unchanged, or None.

        None when applying them again could differ from refreshing: an action other than
        ADD, a refused marker, or a marker not placed in the planning frame.
        """
        out = []
        for marker in markers:
            key = (marker.ns, int(marker.id))
            entry = self._entries.get(key)
            if marker.action != Marker.ADD or entry is None or entry.placed is None or \
                    entry.source != marker_content(marker) or entry.frame_id != self._root:
                return None
            out.append((key, duration_to_seconds(marker.lifetime)))
        return tuple(out)

    def refresh(self, keys: Sequence[Tuple[Tuple[str, int], float]], now: float) -> bool:
        """Restart the lifetimes of entries of a repeated message.

        Returns False (and changes nothing) when one of them is gone: apply it again then.
        """
        self.prune(now)
        if not all(key in self._entries for key, _ in keys):
            return False
        for key, lifetime in keys:
            self._entries[key] = self._entries[key]._replace(
                expires=now + lifetime if lifetime > 0 else math.inf)
        return True

    @staticmethod
    def _root_of(resolve: FrameResolver) -> Optional[str]:
        return getattr(resolve, 'root_link', None)

    def _remove(self, key: Tuple[str, int]) -> None:
        entry = self._entries.pop(key, None)
        if entry is not None:
            for obstacle in entry.local:
                self._owners.pop(obstacle.name, None)

    @staticmethod
    def _place(entry: _Entry, resolve: FrameResolver) -> _Entry:
        T = resolve(entry.frame_id)
        if T is None:
            return entry
        return entry._replace(placed=tuple(place_obstacle(o, T) for o in entry.local))

    def prune(self, now: float) -> None:
        """Drop entries whose lifetime has passed."""
        for key in [k for k, e in self._entries.items() if e.expires <= now]:
            self._remove(key)

    def snapshot(self, now: float, resolve: FrameResolver
                 ) -> Tuple[List[Obstacle], List[MarkerError]]:
        """Live obstacles in the planning frame, and the entries dropped for their frames.

        Entries that arrived before their frame could be placed are placed now; those whose
        frame still cannot be placed are left out (and kept for later).
        """
        self.prune(now)
        obstacles, errors = [], []
        for key, entry in list(self._entries.items()):
            if entry.placed is None:
                try:
                    entry = self._place(entry, resolve)
                except InputError as error:
                    self._remove(key)
                    errors.append(MarkerError('frame', f'marker {key[0]}/{key[1]}: {error}'))
                    continue
                self._entries[key] = entry
            if entry.placed is not None:
                obstacles.extend(entry.placed)
        return obstacles, errors


def frame_resolver(model, root_link: str, positions: Optional[Mapping[str, float]]
                   ) -> FrameResolver:
    """A FrameResolver for a robot model at named joint positions.

    Args:
        model: a RobotModel, or None before the robot is known.
        root_link: the planning frame.
        positions: the current joint state (None before one arrived).
    """
    transforms: Dict[str, np.ndarray] = {}

    def resolve(frame: str) -> Optional[np.ndarray]:
        if model is None:
            return None
        if frame == root_link:
            return np.eye(4)
        if frame not in model.link_names:
            raise InputError(f'frame {frame!r} is neither the planning frame {root_link!r} '
                             f'nor a link of robot {model.name!r}')
        if positions is None:
            return None
        if not transforms:
            missing = [n for n in model.joint_names if n not in positions]
            if missing:
                return None
            q = np.array([positions[n] for n in model.joint_names])
            transforms.update(model.link_transforms(q))
        return transforms[frame]

    resolve.root_link = root_link
    return resolve


# --- results to messages ----------------------------------------------------------------

def trajectory_to_msg(result, stamp: Optional[TimeMsg] = None, frame_id: str = ''
                      ) -> JointTrajectory:
    """A trajectory_msgs/JointTrajectory of a reached PlanResult.

    Raises:
        InputError: the result did not reach its goal, has no trajectory, or its times are
            not strictly increasing after rounding to nanoseconds.
    """
    trajectory = result.trajectory
    if not result.reached or trajectory is None or len(trajectory.times) < 1:
        raise InputError(f'only a reached plan has a trajectory (status {result.status!r})')
    msg = JointTrajectory()
    msg.header = Header(stamp=stamp or TimeMsg(), frame_id=frame_id)
    msg.joint_names = list(result.joint_names)
    previous = -1
    for t, q, v in zip(trajectory.times, trajectory.positions, trajectory.velocities):
        duration = seconds_to_duration(t)
        nanoseconds = duration.sec * 1_000_000_000 + duration.nanosec
        if nanoseconds <= previous:
            raise InputError('trajectory times are not strictly increasing')
        previous = nanoseconds
        msg.points.append(JointTrajectoryPoint(
            positions=[float(x) for x in q], velocities=[float(x) for x in v],
            time_from_start=duration))
    return msg


def hold_trajectory_msg(joint_names: Sequence[str], positions: np.ndarray,
                        stamp: Optional[TimeMsg] = None, frame_id: str = '') -> JointTrajectory:
    """A one-point JointTrajectory that holds ``positions`` (n,) at rest: a stop."""
    msg = JointTrajectory()
    msg.header = Header(stamp=stamp or TimeMsg(), frame_id=frame_id)
    msg.joint_names = list(joint_names)
    msg.points = [JointTrajectoryPoint(positions=[float(x) for x in positions],
                                       velocities=[0.0] * len(joint_names),
                                       time_from_start=DurationMsg())]
    return msg


def stop_trajectory_msg(joint_names: Sequence[str], stamp: Optional[TimeMsg] = None,
                        frame_id: str = '') -> JointTrajectory:
    """An empty JointTrajectory: controllers cancel what they execute and hold position."""
    msg = JointTrajectory()
    msg.header = Header(stamp=stamp or TimeMsg(), frame_id=frame_id)
    msg.joint_names = list(joint_names)
    return msg


def status_to_msg(state: str, goal_id: int, *, name: str, hardware_id: str,
                  status: str = '', message: str = '', result=None,
                  extra: Optional[Mapping[str, str]] = None) -> DiagnosticStatus:
    """The ``~/status`` message of one step of one goal.

    Args:
        state: ``accepted``, ``planning``, ``reached``, ``failed``, ``rejected`` or
            ``preempted``.
        goal_id: the goal's sequence number (counted by the node from 1).
        name: the node's fully qualified name.
        hardware_id: the robot's name.
        status: the planner's status word (``reached``, ``local_minimum``, ...).
        message: what happened, in words.
        result: the PlanResult, when there is one: adds iterations, planning time, clearance.
        extra: more key-value pairs.
    """
    if state in ('accepted', 'planning', 'reached'):
        level = LEVEL_OK
    elif state in ('failed', 'preempted', 'blocked', 'replanning', 'stopped'):
        level = LEVEL_WARN
    else:
        level = LEVEL_ERROR
    values = {'state': state, 'goal_id': str(goal_id), 'status': status or state}
    if result is not None:
        values['iterations'] = str(int(result.iterations))
        values['planning_time'] = f'{result.planning_time:.6f}'
        values['min_clearance'] = f'{result.min_clearance:.6f}' \
            if math.isfinite(result.min_clearance) else 'inf'
        if result.trajectory is not None:
            values['duration'] = f'{result.trajectory.duration:.6f}'
            values['points'] = str(len(result.trajectory.times))
    values.update(extra or {})
    return DiagnosticStatus(level=level, name=name, message=message or state,
                            hardware_id=hardware_id,
                            values=[KeyValue(key=k, value=str(v)) for k, v in values.items()])


def status_values(msg: DiagnosticStatus) -> Dict[str, str]:
    """The key-value pairs of a DiagnosticStatus as a dict."""
    return {kv.key: kv.value for kv in msg.values}


_COLORS = {
    'obstacle': ColorRGBA(r=0.8, g=0.2, b=0.2, a=0.6),
    'path': ColorRGBA(r=0.1, g=0.7, b=0.2, a=1.0),
    'point': ColorRGBA(r=0.2, g=0.4, b=0.9, a=1.0),
    'attractive': ColorRGBA(r=0.1, g=0.8, b=0.1, a=1.0),
    'repulsive': ColorRGBA(r=0.9, g=0.5, b=0.1, a=1.0),
}


def _pose(T: np.ndarray) -> Pose:
    pose = Pose()
    pose.position.x, pose.position.y, pose.position.z = (float(v) for v in T[:3, 3])
    R = T[:3, :3]
    # Shepperd's method on the largest diagonal term, for a well-conditioned quaternion.
    trace = np.trace(R)
    if trace > 0:
        s = 2.0 * math.sqrt(trace + 1.0)
        w, x, y, z = 0.25 * s, (R[2, 1] - R[1, 2]) / s, (R[0, 2] - R[2, 0]) / s, \
            (R[1, 0] - R[0, 1]) / s
    else:
        i = int(np.argmax(np.diag(R)))
        j, k = (i + 1) % 3, (i + 2) % 3
        s = 2.0 * math.sqrt(max(1.0 + R[i, i] - R[j, j] - R[k, k], 1e-12))
        q = np.zeros(3)
        q[i] = 0.25 * s
        q[j] = (R[j, i] + R[i, j]) / s
        q[k] = (R[k, i] + R[i, k]) / s
        w = (R[k, j] - R[j, k]) / s
        x, y, z = q
    pose.orientation.x, pose.orientation.y, pose.orientation.z, pose.orientation.w = \
        float(x), float(y), float(z), float(w)
    return pose


def obstacle_to_marker(obstacle: Obstacle, marker_id: int, frame_id: str,
                       ns: str = 'obstacles', stamp: Optional[TimeMsg] = None) -> Marker:
    """A Marker drawing an obstacle (the inverse of ``marker_to_obstacles`` for one shape)."""
    marker = Marker(ns=ns, id=int(marker_id), action=Marker.ADD)
    marker.header = Header(stamp=stamp or TimeMsg(), frame_id=frame_id)
    marker.pose = _pose(obstacle.T_world_obstacle)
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
    """A MarkerArray of obstacles (ids 0..N-1 in one namespace)."""
    return MarkerArray(markers=[obstacle_to_marker(o, i, frame_id, ns or 'obstacles', stamp)
                                for i, o in enumerate(obstacles)])


def plan_markers(frame_id: str, obstacles: Sequence[Obstacle],
                 end_point_path: Optional[np.ndarray] = None,
                 control_points: Optional[np.ndarray] = None,
                 forces: Sequence[Tuple[np.ndarray, np.ndarray, str]] = (),
                 force_scale: float = 0.1, stamp: Optional[TimeMsg] = None) -> MarkerArray:
    """The ``~/markers`` array: obstacles, end-point path, control points, force arrows.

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
    """Control points and their workspace forces at the start, for drawing.

    This repeats what ``planner.PotentialField`` sums (it keeps no per-point forces): the
    attractive points' forces and each link's floating repulsive force.

    Returns:
        Attractive point positions (P, 3) and (point, force, kind) triples.
    """
    from .planner import PotentialField
    from .potentials import attractive, repulsive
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
