# SPDX-License-Identifier: Apache-2.0
# Copyright 2026 The workspace_pf_planner authors
"""One subscription's messages, taken in a thread of their own instead of by the executor."""

import threading
import time

from rclpy.impl.implementation_singleton import rclpy_implementation as _rclpy
from rclpy.node import Node
from rclpy.qos import QoSProfile


class MessageTaker:
    """Takes one subscription's messages in a thread of its own, in batches while ``busy()``.

    rclpy's executor rebuilds a node's whole wait set in Python for every message it takes
    (subscriptions, parameter services, event handlers), holding the GIL each time, and any
    thread woken per message takes the GIL from the planning thread, so fast joint states
    would slow every plan down. This thread waits on
    the one subscription (as ``rclpy.wait_for_message`` does) and takes every queued message
    in order; while ``busy()`` (a plan runs) it then sleeps ``busy_interval``, so that the
    planning thread is interrupted 10 times a second (the subscription's queue must hold a
    tenth of a second of messages). Otherwise each message is taken as it arrives.
    """

    def __init__(self, node: Node, msg_type, topic: str, qos: QoSProfile, callback, logger,
                 busy, busy_interval: float = 0.1):
        """Subscribe (on ``node``, which no executor spins); ``start`` begins taking."""
        self._node = node
        self._subscription = node.create_subscription(msg_type, topic, callback, qos)
        self._wake = node.create_guard_condition(lambda: None)
        self._callback, self._logger = callback, logger
        self._busy, self._busy_interval = busy, busy_interval
        self._closing = False
        self._thread = threading.Thread(target=self._run, name=f'take {topic}', daemon=True)

    def start(self) -> None:
        """Start the taking thread."""
        self._thread.start()

    def close(self) -> None:
        """Stop the taking thread and wait for it."""
        self._closing = True
        self._wake.trigger()
        self._thread.join(timeout=5.0)

    def _run(self) -> None:
        subscription, context = self._subscription, self._node.context
        wait_set = _rclpy.WaitSet(1, 1, 0, 0, 0, 0, context.handle)
        while not self._closing:
            try:
                with subscription.handle, self._wake.handle, context.handle:
                    wait_set.clear_entities()
                    wait_set.add_subscription(subscription.handle)
                    wait_set.add_guard_condition(self._wake.handle)
                    wait_set.wait(500_000_000)  # 0.5 s: closing is seen even if not woken
                    while not self._closing:
                        taken = subscription.handle.take_message(subscription.msg_type, False)
                        if taken is None:
                            break
                        self._callback(taken[0])
            except Exception as error:  # The thread must outlive any bug; say what broke.
                if self._closing or not context.ok():
                    return
                self._logger.error(f'taking {subscription.topic_name}: '
                                   f'{type(error).__name__}: {error}')
                time.sleep(self._busy_interval)  # a lasting fault must not spin the loop
            if self._busy():
                time.sleep(self._busy_interval)
