# SPDX-License-Identifier: Apache-2.0
# Copyright 2026 The workspace_pf_planner authors
"""The node's parameter descriptors and the validation of a change, without rclpy.init."""

from rcl_interfaces.msg import ParameterType
from rclpy.parameter import Parameter

from workspace_pf_planner.params import PARAMETERS, PlannerParameters
from workspace_pf_planner.ros.parameters import (NODE_PARAMETERS, parameter_descriptor,
                                                 parameter_value, validate)


def test_descriptors_carry_type_range_and_read_only():
    """Show a float's range, an int's range, a string list's type and read-only flags."""
    timeout = parameter_descriptor('joint_state_timeout', NODE_PARAMETERS['joint_state_timeout'])
    assert timeout.type == ParameterType.PARAMETER_DOUBLE
    assert (timeout.floating_point_range[0].from_value,
            timeout.floating_point_range[0].to_value) == (0.0, 3600.0)
    size = parameter_descriptor('mesh_max_file_size', NODE_PARAMETERS['mesh_max_file_size'])
    assert size.type == ParameterType.PARAMETER_INTEGER and size.integer_range[0].step == 1
    paths = parameter_descriptor('package_paths', NODE_PARAMETERS['package_paths'])
    assert paths.type == ParameterType.PARAMETER_STRING_ARRAY and not paths.read_only
    urdf = parameter_descriptor('robot_description', NODE_PARAMETERS['robot_description'])
    assert urdf.read_only
    assert not set(NODE_PARAMETERS) & set(PARAMETERS), 'one name, one meaning'


def test_values_in_the_form_the_core_takes():
    """Show lists become tuples and scalars stay as they are."""
    assert parameter_value(Parameter('a', Parameter.Type.STRING_ARRAY, ['x', 'y'])) == ('x', 'y')
    assert parameter_value(Parameter('b', Parameter.Type.DOUBLE, 0.5)) == 0.5


def test_a_change_is_refused_unless_the_whole_set_stays_valid():
    """Show a negative influence_distance and an empty directory are refused with reasons."""
    current = PlannerParameters()
    assert validate(current, [Parameter('influence_distance', value=0.2)]).successful
    bad = validate(current, [Parameter('influence_distance', value=-0.1)])
    assert not bad.successful and 'influence_distance' in bad.reason
    empty = validate(current, [Parameter('package_paths', Parameter.Type.STRING_ARRAY, [''])])
    assert not empty.successful and empty.reason == 'package_paths must be directories'
    assert validate(current, [Parameter('publish_markers', value=False)]).successful
