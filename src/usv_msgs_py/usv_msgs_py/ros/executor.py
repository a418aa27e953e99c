"""
The executor every node spins in, chosen once.

``rclpy.experimental.EventsExecutor`` handles a message in a fraction of the default
executor's millisecond, which is what lets the lockstep graph run ten times faster than real
time on two cores; ``USV_EXECUTOR=single`` falls back to the SingleThreadedExecutor. The
EventsExecutor has no guard conditions, so the nodes' callbacks store their message and then
call the node's step method directly.
"""

import os
import sys
import time
from typing import Callable, List, Optional, Tuple

import rclpy
from rclpy.executors import Executor, ExternalShutdownException, SingleThreadedExecutor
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


def run_node(name: str, make_node: Callable[[], Node], args: Optional[List[str]] = None,
             errors: Tuple[type, ...] = (), done: Optional[Callable[[Node], bool]] = None,
             linger_s: float = 0.0, on_exit: Optional[Callable[[Node], None]] = None,
             interrupted: Callable[[Optional[Node]], int] = lambda node: 0) -> int:
    """
    Run a node as its ``main``: init, build, spin, and always clean up.

    :param errors: start-up errors (besides bad parameters) that end the node with one line on
        stderr and exit status 2.
    :param done: spin until it returns True (default: until shutdown or a signal).
    :param on_exit: called with the node before it is destroyed (the recorder closes its bag).
    :param interrupted: exit status after SIGINT / shutdown, given the node (or None).
    :returns: the process exit status.
    """
    from usv_msgs_py.ros.params import STARTUP_ERRORS

    rclpy.init(args=args)
    node = None
    try:
        node = make_node()
        spin_until(node, (lambda: done(node)) if done else (lambda: False), linger_s)
    except STARTUP_ERRORS + tuple(errors) as exc:
        print(f'{name}: error: {exc}', file=sys.stderr)
        return 2
    except (KeyboardInterrupt, ExternalShutdownException):
        return interrupted(node)
    finally:
        if node is not None:
            if on_exit is not None:
                on_exit(node)
            node.destroy_node()
        rclpy.try_shutdown()
    return 0
