"""
The executor every node spins in, chosen once.

``rclpy.experimental.EventsExecutor`` handles a message in a fraction of the default
executor's millisecond, which is what lets the lockstep graph run ten times faster than real
time on two cores; ``USV_EXECUTOR=single`` falls back to the SingleThreadedExecutor. The
EventsExecutor has no guard conditions, so the nodes' callbacks store their message and then
call the node's step method directly.
"""

import os
import time
from typing import Callable

import rclpy
from rclpy.executors import Executor, SingleThreadedExecutor
from rclpy.node import Node


def make_executor() -> Executor:
    """Return the EventsExecutor, or the SingleThreadedExecutor with USV_EXECUTOR=single."""
    if os.environ.get('USV_EXECUTOR', 'events') != 'single':
        try:
            from rclpy.experimental import EventsExecutor
            return EventsExecutor()
        except ImportError:
            pass
    return SingleThreadedExecutor()


def spin_until(node: Node, done: Callable[[], bool], linger_s: float = 0.0) -> None:
    """Spin ``node`` until ``done()`` (or shutdown), then ``linger_s`` more seconds."""
    executor = make_executor()
    executor.add_node(node)
    try:
        while rclpy.ok() and not done():
            executor.spin_once(timeout_sec=0.05)
        end = time.monotonic() + linger_s
        while rclpy.ok() and time.monotonic() < end:
            executor.spin_once(timeout_sec=0.05)
    finally:
        executor.remove_node(node)
        executor.shutdown()
