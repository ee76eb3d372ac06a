# SPDX-License-Identifier: Apache-2.0
# Copyright 2026 The workspace_pf_planner authors
"""The spinning thread: it takes messages, and it has ended before its nodes are destroyed."""

import threading
import time

import pytest
import rclpy
from ros_test_support import isolated_domain
from std_msgs.msg import String

from workspace_pf_planner.ros.spinning import SpinningThread


@pytest.fixture
def context():
    """A context of its own on an isolated loopback domain."""
    with isolated_domain():
        context = rclpy.Context()
        rclpy.init(context=context)
        yield context
        rclpy.try_shutdown(context=context)


def test_takes_messages_and_has_ended_when_stopped(context):
    """Show messages taken while spinning, and the thread gone right after ``stop``."""
    node = rclpy.create_node('spinning_test', context=context)
    received = threading.Event()
    node.create_subscription(String, 'spinning_test', lambda m: received.set(), 10)
    publisher = node.create_publisher(String, 'spinning_test', 10)
    spinning = SpinningThread(context, [node], name='spinning_test')
    deadline = time.monotonic() + 20.0
    while not received.wait(0.1):
        publisher.publish(String(data='x'))
        assert time.monotonic() < deadline, 'no message taken by the spinning thread'
    begun = time.monotonic()
    spinning.stop()
    assert time.monotonic() - begun < 1.0
    assert 'spinning_test' not in [t.name for t in threading.enumerate()]
    node.destroy_node()


def test_a_callback_that_does_not_return_is_named(context):
    """Show that ``stop`` says so, instead of waiting for ever, when a callback hangs."""
    node = rclpy.create_node('spinning_stuck', context=context)
    release, entered = threading.Event(), threading.Event()

    def stuck():
        entered.set()
        release.wait(30.0)
    node.create_timer(0.01, stuck)
    spinning = SpinningThread(context, [node])
    assert entered.wait(10.0)
    with pytest.raises(RuntimeError, match='a callback does not return'):
        spinning.stop(timeout=0.5)
    release.set()
    spinning.stop()
    node.destroy_node()
