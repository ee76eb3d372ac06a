# SPDX-License-Identifier: Apache-2.0
# Copyright 2026 The workspace_pf_planner authors
"""The obstacle store: actions, lifetimes, frames and names of marker entries."""

import math

from builtin_interfaces.msg import Duration
import numpy as np
import pytest
from ros_test_support import make_marker, root_only
from visualization_msgs.msg import Marker

from workspace_pf_planner.exceptions import InputError
from workspace_pf_planner.ros.marker_obstacles import marker_to_obstacles
from workspace_pf_planner.ros.obstacle_store import frame_resolver, ObstacleStore


@pytest.mark.parametrize('kind', [Marker.ARROW, Marker.LINE_STRIP, Marker.LINE_LIST,
                                  Marker.TEXT_VIEW_FACING, 42])
def test_unsupported_marker_types_are_refused_by_name(kind):
    """Show that non-obstacle marker types are refused with their type named."""
    with pytest.raises(InputError, match='not an obstacle shape'):
        marker_to_obstacles(make_marker(kind))
    store = ObstacleStore()
    error = store.apply(make_marker(kind), 0.0, root_only)
    assert error is not None and error.cause == 'type' and len(store) == 0


def test_store_add_modify_delete_deleteall():
    """Show ADD/MODIFY replacing by (ns, id), DELETE of one, DELETEALL per ns and overall."""
    store = ObstacleStore()
    for ns, marker_id in (('a', 1), ('a', 2), ('b', 1)):
        marker = make_marker(Marker.CUBE, ns=ns, marker_id=marker_id)
        assert store.apply(marker, 0.0, root_only) is None
    assert store.apply(make_marker(Marker.SPHERE, (0.2, 0.2, 0.2), ns='a', marker_id=1), 0.0,
                       root_only) is None
    obstacles, _ = store.snapshot(0.0, root_only)
    kinds = {o.name: o.kind for o in obstacles}
    assert kinds == {'a/1': 'sphere', 'a/2': 'box', 'b/1': 'box'}
    delete = make_marker(Marker.CUBE, ns='a', marker_id=2)
    delete.action = Marker.DELETE
    store.apply(delete, 0.0, root_only)
    assert sorted(o.name for o in store.snapshot(0.0, root_only)[0]) == ['a/1', 'b/1']
    delete_ns = Marker(ns='a', action=Marker.DELETEALL)
    store.apply(delete_ns, 0.0, root_only)
    assert [o.name for o in store.snapshot(0.0, root_only)[0]] == ['b/1']
    store.apply(Marker(action=Marker.DELETEALL), 0.0, root_only)
    assert store.snapshot(0.0, root_only)[0] == []


def test_refused_add_keeps_previous_entry():
    """Show that a bad MODIFY leaves the entry it would have replaced in place."""
    store = ObstacleStore()
    store.apply(make_marker(Marker.CUBE), 0.0, root_only)
    error = store.apply(make_marker(Marker.CUBE, (0.0, 1.0, 1.0)), 0.0, root_only)
    assert error is not None and 'scale' in error.message
    [box] = store.snapshot(0.0, root_only)[0]
    assert box.size == (1.0, 1.0, 1.0)


def test_lifetime_expires_entries():
    """Show that a marker with a lifetime disappears after it; zero lifetime is forever."""
    store = ObstacleStore()
    brief = make_marker(Marker.CUBE, marker_id=1)
    brief.lifetime = Duration(sec=1, nanosec=500_000_000)
    store.apply(brief, 10.0, root_only)
    store.apply(make_marker(Marker.CUBE, marker_id=2), 10.0, root_only)
    assert len(store.snapshot(11.4, root_only)[0]) == 2
    assert [o.name for o in store.snapshot(11.6, root_only)[0]] == ['test/2']
    assert [o.name for o in store.snapshot(1e9, root_only)[0]] == ['test/2']


def test_frames_root_link_and_unknown(two_link_model):
    """Show that link frames are placed by forward kinematics and unknown frames are named."""
    state = {'joint1': math.pi / 2, 'joint2': 0.0}
    resolve = frame_resolver(two_link_model, two_link_model.root_link, state)
    store = ObstacleStore()
    assert store.apply(make_marker(Marker.CUBE, frame='link2', position=(0.5, 0, 0)), 0.0,
                       resolve) is None
    [box] = store.snapshot(0.0, resolve)[0]
    # link2's origin is at the elbow, (0, 1, 0) with joint1 at 90 degrees; +x of link2 is +y.
    np.testing.assert_allclose(box.T_world_obstacle[:3, 3], [0.0, 1.5, 0.0], atol=1e-12)
    error = store.apply(make_marker(Marker.CUBE, frame='camera_optical', marker_id=7), 0.0,
                        resolve)
    assert error.cause == 'frame' and 'camera_optical' in error.message
    error = store.apply(make_marker(Marker.CUBE, frame='', marker_id=8), 0.0, resolve)
    assert error.cause == 'frame'
    # Leading slashes (tf1 style) name the same frame.
    assert store.apply(make_marker(Marker.CUBE, frame='/base_link', marker_id=9), 0.0,
                       resolve) is None


def test_markers_before_the_robot_are_placed_later(two_link_model):
    """Show that a marker arriving before the robot waits, then is placed or dropped."""
    store = ObstacleStore()
    early = frame_resolver(None, '', None)
    assert store.apply(make_marker(Marker.CUBE, frame='link1', marker_id=1), 0.0, early) is None
    assert store.apply(make_marker(Marker.CUBE, frame='elsewhere', marker_id=2), 0.0,
                       early) is None
    assert store.snapshot(0.0, early) == ([], [])
    resolve = frame_resolver(two_link_model, two_link_model.root_link,
                             {'joint1': 0.0, 'joint2': 0.0})
    obstacles, errors = store.snapshot(0.0, resolve)
    assert [o.name for o in obstacles] == ['test/1']
    assert len(errors) == 1 and 'elsewhere' in errors[0].message
    assert len(store) == 1


def test_marker_names_that_clash_are_refused():
    """Show that a CUBE 'a/1' id 0 cannot take the name 'a/1/0' of a list marker's point."""
    store = ObstacleStore()
    points = make_marker(Marker.SPHERE_LIST, (0.1, 0.1, 0.1), ns='a', marker_id=1,
                         points=[(0, 0, 1), (0, 1, 1)])
    assert store.apply(points, 0.0, root_only) is None
    cube = make_marker(Marker.CUBE, (0.1, 0.1, 0.1), ns='a/1', marker_id=0)
    error = store.apply(cube, 0.0, root_only)
    assert error is not None and error.cause == 'name' and "'a/1/0'" in error.message
    obstacles, _ = store.snapshot(0.0, root_only)
    assert sorted(o.name for o in obstacles) == ['a/1/0', 'a/1/1']
    points.action = Marker.DELETE
    assert store.apply(points, 0.0, root_only) is None
    assert store.apply(cube, 0.0, root_only) is None  # The name is free again.
    assert [o.name for o in store.snapshot(0.0, root_only)[0]] == ['a/1/0']
