# SPDX-License-Identifier: Apache-2.0
# Copyright 2026 The workspace_pf_planner authors
"""The node's perception inputs without rclpy.init: held objects, frames, the cloud layer."""

import numpy as np
import pytest
from rclpy.parameter import Parameter
from visualization_msgs.msg import Marker

from ros_test_support import make_marker, REPO_ROOT
from workspace_pf_planner.collision.robot_geometry import RobotGeometry
from workspace_pf_planner.model.robot_model import RobotModel
from workspace_pf_planner.params import PlannerParameters
from workspace_pf_planner.perception.held_geometry import HeldGeometry
from workspace_pf_planner.perception.scene_inputs import CloudInputs, PerceptionSettings
from workspace_pf_planner.ros.attached_intake import HeldObjects
from workspace_pf_planner.ros.obstacle_store import frame_resolver
from workspace_pf_planner.ros.parameters import validate
from workspace_pf_planner.ros.perceived_store import framed_resolver, PerceivedStore

URDF = str(REPO_ROOT / 'config' / 'two_link.urdf')
SETTINGS = PerceptionSettings(world_frame='world',
                              world_to_planning_frame=(1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0),
                              static_frames=('camera world 0 0 2 0 0 0 1',
                                             'tip_camera tool_link 0.1 0 0 0 0 0 1'))


@pytest.fixture(scope='module')
def model():
    """Return the two-link arm."""
    return RobotModel.from_urdf_file(URDF)


def test_held_objects_attach_replace_and_detach(model):
    """A cube on tool_link is held; a second replaces it; DELETE and DELETEALL detach."""
    held = HeldObjects()
    cube = make_marker(Marker.CUBE, (0.1, 0.1, 0.1), ns='held', marker_id=1, frame='tool_link')
    assert held.apply(cube, model) is None
    (item,) = held.objects()
    assert item.link == 'tool_link' and item.name == 'held/1' and item.touch_links == ()
    before = held.objects()
    assert held.apply(make_marker(Marker.SPHERE, (0.2, 0.2, 0.2), ns='held', marker_id=1,
                                  frame='link2'), model) is None
    assert held.objects() is not before and held.objects()[0].link == 'link2'
    assert held.objects()[0].touch_links == ('tool_link',), 'the links below link2'
    delete = make_marker(Marker.CUBE, ns='held', marker_id=1)
    delete.action = Marker.DELETE
    assert held.apply(delete, model) is None and len(held) == 0
    held.apply(cube, model)
    clear = Marker(action=Marker.DELETEALL)
    assert held.apply(clear, model) is None and held.objects() == ()


def test_held_objects_refuse_frames_touch_links_and_shapes_with_reasons(model):
    """Unknown links, unknown touch links, no robot and non-shapes are refused, naming why."""
    held = HeldObjects()
    cube = make_marker(Marker.CUBE, (0.1, 0.1, 0.1), frame='gripper')
    assert 'not a link' in held.apply(cube, model).message
    cube.header.frame_id = 'tool_link'
    assert 'attach_touch_links' in held.apply(cube, model, touch_links=('finger',)).message
    assert 'no robot model' in held.apply(cube, None).message
    arrow = make_marker(Marker.ARROW, frame='tool_link')
    assert held.apply(arrow, model).cause == 'shape'
    assert held.objects() == ()


def test_markers_come_in_world_and_static_frames(model):
    """The world frame, a camera in it and a camera on the tool place markers exactly."""
    frames = SETTINGS.frames(model.root_link)
    resolve = framed_resolver(frame_resolver(model, model.root_link,
                                             {'joint1': 0.0, 'joint2': 0.0}), frames)
    np.testing.assert_allclose(resolve('world')[:3, 3], [-1.0, 0.0, 0.0])
    np.testing.assert_allclose(resolve('camera')[:3, 3], [-1.0, 0.0, 2.0])
    np.testing.assert_allclose(resolve('tip_camera')[:3, 3], [2.1, 0.0, 0.0])
    np.testing.assert_allclose(resolve('link2')[:3, 3], [1.0, 0.0, 0.0])
    with pytest.raises(Exception, match='nowhere'):
        resolve('nowhere')
    assert resolve.root_link == model.root_link


def test_snapshots_hold_the_cloud_and_its_namespace_is_refused(model):
    """A taken cloud's boxes are in every snapshot; a marker in ns 'pointcloud' is refused."""
    cloud = CloudInputs(SETTINGS)
    store = PerceivedStore(cloud)
    resolve = frame_resolver(model, model.root_link, {'joint1': 0.0, 'joint2': 0.0})
    marker = make_marker(Marker.CUBE, (0.1, 0.1, 0.1), ns='pointcloud', marker_id=0)
    assert 'pointcloud' in store.apply(marker, 0.0, resolve).message

    class Header:
        frame_id = 'world'

    class Field:
        def __init__(self, name, offset):
            self.name, self.offset, self.datatype, self.count = name, offset, 7, 1

    class Cloud:
        header = Header()
        fields = [Field('x', 0), Field('y', 4), Field('z', 8)]
        height, width, point_step, row_step, is_bigendian = 1, 2, 12, 24, False
        # Two points in the world frame, 1 m from the planning frame's origin.
        data = np.array([[2.5, 0.5, 0.0], [2.5, 0.52, 0.0]], np.float32).tobytes()

    take = cloud.layer_of(Cloud(), model, model.link_pose_array(np.zeros(2)), lambda: 0.0)
    cloud.put(take.layer, 0.0)
    obstacles, _ = store.snapshot(0.0, resolve)
    assert obstacles and all(o.name.startswith('pointcloud/') for o in obstacles)
    centre = np.mean([o.T_world_obstacle[:3, 3] for o in obstacles], axis=0)
    np.testing.assert_allclose(centre, [1.5, 0.51, 0.0], atol=0.02)


def test_frame_parameters_are_validated_as_a_set():
    """A malformed static frame and a cycle are refused with the reason; a good one passes."""
    current = PlannerParameters()
    good = Parameter('static_frames', Parameter.Type.STRING_ARRAY, ['cam world 0 0 1 0 0 0 1'])
    assert validate(current, [good]).successful
    bad = validate(current, [Parameter('static_frames', Parameter.Type.STRING_ARRAY,
                                       ['cam world 0 0 1'])])
    assert not bad.successful and 'cam' in bad.reason
    cycle = validate(current, [Parameter('static_frames', Parameter.Type.STRING_ARRAY,
                                         ['a b 0 0 0 0 0 0 1', 'b a 0 0 0 0 0 0 1'])])
    assert not cycle.successful and 'cycle' in cycle.reason
    pose = validate(current, [Parameter('world_to_planning_frame',
                                        Parameter.Type.DOUBLE_ARRAY, [0.0, 1.0])])
    assert not pose.successful and 'seven' in pose.reason


def test_held_geometry_is_built_once_per_geometry_and_objects(model):
    """The same geometry and objects give the same held geometry; no objects, the plain one."""
    geometry = RobotGeometry(model)
    held = HeldObjects()
    held.apply(make_marker(Marker.CUBE, (0.1, 0.1, 0.1), marker_id=2, frame='tool_link',
                           position=(0.2, 0.0, 0.0)), model)
    cache, params = HeldGeometry(), PlannerParameters()
    assert cache.get(geometry, (), (), params) == (model, geometry)
    first = cache.get(geometry, held.objects(), (), params)
    assert cache.get(geometry, held.objects(), (), params) is first
    held_model, held_geometry = first
    assert len(held_geometry.elements) == len(geometry.elements) + 1
    assert held_model.attached_objects == held.objects()
