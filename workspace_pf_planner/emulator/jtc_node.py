# SPDX-License-Identifier: Apache-2.0
# Copyright 2026 The workspace_pf_planner authors
"""A ROS 2 node that stands in for a Jazzy joint_trajectory_controller and its arm.

It subscribes ``joint_trajectory``, refuses what the controller refuses (logged as the
controller logs it and published on ``~/refusals``), executes what it accepts as the
controller interpolates it (each acceptance published on ``~/accepted`` as JSON: the
controller's time of arrival ``time`` [s] and the number of ``points``), and publishes the
arm's ``joint_states`` (positions and velocities) at ``state_rate``: each cycle, the state
the arm reached (the previous command, as a perfectly tracking arm reports it, stamped with the
time it was commanded for), then the controller computes the next command. A message counts
from when it was sent, as a real-time controller takes it, however late this process does.
Every refusal and every command step is kept in ``node.controller`` for a test or the demo
that runs the node in its own process; the console script keeps the last ``KEEP_SECONDS``
of steps.
"""

import json
import threading
from typing import Optional, Sequence

from rcl_interfaces.msg import FloatingPointRange, ParameterDescriptor
import rclpy
from rclpy.context import Context
from rclpy.executors import ExternalShutdownException
from rclpy.node import Node
from rclpy.time import Time
from sensor_msgs.msg import JointState
from std_msgs.msg import String
from trajectory_msgs.msg import JointTrajectory

from ..exceptions import ParameterError
from .jtc_rules import EmulatedController, Trajectory, TrajectoryPoint

# How long the console script keeps the command steps it executed [s].
KEEP_SECONDS = 60.0


def _seconds(sec: int, nanosec: int) -> float:
    return sec + nanosec * 1e-9


def arrival_time(info, now: float) -> float:
    """Return when a real-time controller took a message received at ``now`` [s].

    It takes a message at its first cycle after it was sent; this process may take it late
    (a starved executor): it counts from its sending (``info``'s source timestamp).
    """
    sent = info.get('source_timestamp', 0) * 1e-9
    return min(now, sent) if sent > 0.0 else now


def trajectory_from_msg(msg: JointTrajectory) -> Trajectory:
    """Return the message as the plain data the controller's rules take."""
    points = tuple(TrajectoryPoint(
        time_from_start=_seconds(p.time_from_start.sec, p.time_from_start.nanosec),
        positions=tuple(p.positions), velocities=tuple(p.velocities),
        accelerations=tuple(p.accelerations), effort=tuple(p.effort)) for p in msg.points)
    return Trajectory(tuple(msg.joint_names), points,
                      _seconds(msg.header.stamp.sec, msg.header.stamp.nanosec))


class ControllerEmulator(Node):
    """The controller and an arm that follows its command exactly."""

    def __init__(self, joints: Optional[Sequence[str]] = None,
                 initial_positions: Optional[Sequence[float]] = None, *,
                 context: Optional[Context] = None, node_name: str = 'jtc_emulator',
                 keep_seconds: Optional[float] = None, **kwargs):
        """Declare the parameters, create the subscription, publishers and state timer.

        Args:
            joints: default of the ``joints`` parameter.
            initial_positions: default of ``initial_positions`` (zeros when empty).
            context: the rclpy context to live in.
            node_name: the node's name.
            keep_seconds: how long the command steps are kept [s] (None: all of them).
            kwargs: passed on to ``Node`` (e.g. ``parameter_overrides``).

        Raises:
            ParameterError: no joints, or not one initial position per joint.
        """
        super().__init__(node_name, context=context, **kwargs)
        joints = self.declare_parameter(
            'joints', list(joints or ['']),
            ParameterDescriptor(description="The controller's joints.", read_only=True)).value
        initial = self.declare_parameter(
            'initial_positions', [float(x) for x in (initial_positions or [0.0] * len(joints))],
            ParameterDescriptor(description='Positions at start, one per joint [rad or m].',
                                read_only=True)).value
        rate = self.declare_parameter('state_rate', 250.0, ParameterDescriptor(
            description='Control cycles and joint_states per second [Hz].', read_only=True,
            floating_point_range=[FloatingPointRange(from_value=100.0, to_value=500.0)])).value
        partial = self.declare_parameter('allow_partial_joints_goal', False, ParameterDescriptor(
            description='Accept trajectories that name only some of the joints.',
            read_only=True)).value
        nonzero = self.declare_parameter(
            'allow_nonzero_velocity_at_trajectory_end', False, ParameterDescriptor(
                description='Accept trajectories whose last point still moves.',
                read_only=True)).value
        if not joints or '' in joints:
            raise ParameterError('the joints parameter must name the joints')
        if len(initial) != len(joints):
            raise ParameterError(f'{len(initial)} initial_positions for {len(joints)} joints')
        self.controller = EmulatedController(
            tuple(joints), [float(x) for x in initial], update_period=1.0 / rate,
            allow_partial_joints_goal=partial,
            allow_nonzero_velocity_at_trajectory_end=nonzero,
            keep_steps=None if keep_seconds is None else max(1, int(keep_seconds * rate)))
        self.lock = threading.Lock()
        self._state_pub = self.create_publisher(JointState, 'joint_states', 10)
        self._refusal_pub = self.create_publisher(String, '~/refusals', 10)
        self._accepted_pub = self.create_publisher(String, '~/accepted', 10)
        self.create_subscription(JointTrajectory, 'joint_trajectory', self._on_trajectory, 10)
        self.create_timer(1.0 / rate, self._on_cycle)

    def now_seconds(self) -> float:
        """Return the node's clock in seconds."""
        return self.get_clock().now().nanoseconds * 1e-9

    def _on_trajectory(self, msg: JointTrajectory, info) -> None:
        trajectory = trajectory_from_msg(msg)
        arrival = arrival_time(info, self.now_seconds())
        with self.lock:
            reason = self.controller.receive(trajectory, arrival)
        if reason is not None:
            self.get_logger().error(reason)
            self._refusal_pub.publish(String(data=reason))
        else:
            self._accepted_pub.publish(String(data=json.dumps(
                {'time': arrival, 'points': len(trajectory.points)})))

    def _on_cycle(self) -> None:
        # One ros2_control cycle: read the arm (it reached the previous command), publish that
        # as joint_state_broadcaster does, then the controller's update writes the next command.
        now = self.now_seconds()
        with self.lock:
            measured, commanded_for = self.controller.command, self.controller.command_time
            self.controller.update(now)
        # Stamped with the time it was commanded for: a late cycle reports an old state.
        when = now if commanded_for is None else min(now, commanded_for)
        msg = JointState(name=list(self.controller.joints),
                         position=measured.positions.tolist(),
                         velocity=measured.velocities.tolist())
        msg.header.stamp = Time(nanoseconds=int(round(when * 1e9))).to_msg()
        self._state_pub.publish(msg)


def main(args=None) -> None:
    """Run the emulator (console script ``jtc_emulator``)."""
    rclpy.init(args=args)
    node = None
    try:
        # Run for hours, the steps would grow by the rate; a test or the demo keeps them all.
        node = ControllerEmulator(keep_seconds=KEEP_SECONDS)
        rclpy.spin(node)
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    except ParameterError as error:
        rclpy.logging.get_logger('jtc_emulator').fatal(str(error))
        raise SystemExit(1) from error
    finally:
        if node is not None:
            node.destroy_node()
        rclpy.try_shutdown()


if __name__ == '__main__':
    main()
