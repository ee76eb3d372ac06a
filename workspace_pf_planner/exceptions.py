# SPDX-License-Identifier: Apache-2.0
# Copyright 2026 The workspace_pf_planner authors
"""Typed errors of the planner, rooted at one base class."""


class PlannerError(Exception):
    """Base class of every error this package raises on purpose."""


class InputError(PlannerError):
    """Input the user can fix: a scene, a parameter, a URDF, a goal, a message."""


class UrdfError(InputError):
    """A robot description that cannot be parsed or used."""


class ResourceError(InputError):
    """A file or ``package://`` URI that cannot be resolved or read."""


class ParameterError(InputError):
    """A planner parameter outside its valid range or of the wrong shape."""


class UnknownJointError(InputError):
    """A joint name that the robot model does not have or does not plan."""
