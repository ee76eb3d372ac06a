# SPDX-License-Identifier: Apache-2.0
# Copyright 2026 The workspace_pf_planner authors
"""An executor spinning its nodes in a thread of its own, stopped before its nodes are."""

import threading
from typing import Iterable, Optional

from rclpy.context import Context
from rclpy.executors import Executor, ExternalShutdownException, SingleThreadedExecutor
from rclpy.node import Node


class SpinningThread:
    """Spin ``nodes`` on ``executor`` (default: a single-threaded one) in a daemon thread.

    ``stop`` ends the spinning and waits for the thread, and only then shuts the executor
    down: a node destroyed, or an executor shut down, while another thread waits on its
    entities can hang or crash the process (ros2/rclpy#205, #663). Destroy the nodes after.
    """

    def __init__(self, context: Context, nodes: Iterable[Node],
                 executor: Optional[Executor] = None, name: str = 'spin',
                 period: float = 0.1) -> None:
        """Add the nodes and start spinning; ``period`` bounds how long ``stop`` waits [s]."""
        self.executor = executor if executor is not None else \
            SingleThreadedExecutor(context=context)
        for node in nodes:
            self.executor.add_node(node)
        self._period = period
        self._stopping = threading.Event()
        self._thread = threading.Thread(target=self._spin, name=name, daemon=True)
        self._thread.start()

    def _spin(self) -> None:
        try:
            while not self._stopping.is_set() and self.executor.context.ok():
                self.executor.spin_once(timeout_sec=self._period)
        except ExternalShutdownException:
            pass  # the context was shut down: nothing more to take

    def stop(self, timeout: float = 10.0) -> None:
        """Stop spinning, wait for the thread, shut the executor down; raise if it hangs."""
        self._stopping.set()
        self.executor.wake()
        self._thread.join(timeout)
        if self._thread.is_alive():
            raise RuntimeError(f'the executor thread {self._thread.name!r} still runs '
                               f'{timeout} s after it was stopped: a callback does not return')
        self.executor.shutdown()
