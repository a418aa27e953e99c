"""planner_node in-process with real rclpy: a late subscriber gets the latched path and map."""

import os
import time

from geometry_msgs.msg import PoseStamped
from nav_msgs.msg import OccupancyGrid, Path
import pytest
import rclpy
from rclpy.executors import SingleThreadedExecutor
from usv_msgs_py.ros import convert, qos
from usv_planner.planner_node import PlannerNode


@pytest.fixture
def context():
    ctx = rclpy.Context()
    # A domain of its own (from the pid), so parallel test runs never hear each other.
    rclpy.init(context=ctx, domain_id=100 + os.getpid() % 100)
    try:
        yield ctx
    finally:
        rclpy.try_shutdown(context=ctx)


def spin_until(executor, done, seconds=20.0):
    end = time.monotonic() + seconds
    while time.monotonic() < end and not done():
        executor.spin_once(timeout_sec=0.05)
    return done()


def test_late_subscriber_gets_path_and_map_and_replans(context):
    planner = PlannerNode(context=context)
    executor = SingleThreadedExecutor(context=context)
    executor.add_node(planner)
    listener = rclpy.create_node('late_listener', context=context)
    try:
        spin_until(executor, lambda: False, 1.0)  # the planner published long before
        paths, maps = [], []
        listener.create_subscription(Path, '/planner/path', paths.append, qos.LATCHED)
        listener.create_subscription(OccupancyGrid, '/map', maps.append, qos.LATCHED)
        executor.add_node(listener)
        assert spin_until(executor, lambda: paths and maps)
        first = convert.path_to_waypoints(paths[0])
        assert first.points[0] == (1961.0, 2490.0) and first.points[-1] == (1664.0, 3859.0)
        assert maps[0].info.width == 1207 and maps[0].info.height == 1915
        assert paths[0].header.frame_id == 'map' and maps[0].header.frame_id == 'map'

        pub = listener.create_publisher(PoseStamped, '/goal_pose', qos.GOAL)
        land = PoseStamped()
        land.pose.position.x, land.pose.position.y = 200.0, 6000.0  # on land: refused
        pub.publish(land)
        spin_until(executor, lambda: False, 1.0)
        assert len(paths) == 1  # the old path stays
        goal = PoseStamped()
        goal.pose.position.x, goal.pose.position.y = 1690.0, 6000.0
        pub.publish(goal)
        assert spin_until(executor, lambda: len(paths) == 2)
        assert convert.path_to_waypoints(paths[1]).points[-1] == (1690.0, 6000.0)
    finally:
        executor.shutdown()
        listener.destroy_node()
        planner.destroy_node()
