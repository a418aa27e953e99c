"""
``planner_node``: layer 1 on the ROS graph.

Plans once at start-up from ``start`` to ``goal`` and publishes ``/planner/path``
(nav_msgs/Path) and ``/map`` (nav_msgs/OccupancyGrid), both reliable + transient local depth 1
so late subscribers (Foxglove, a restarted node, the recorder) still get them; headers carry
the node clock, i.e. sim time under ``use_sim_time``. A ``geometry_msgs/PoseStamped`` on
``/goal_pose`` (what Foxglove's publish tool sends) replans from the current start to it; an
unreachable goal is logged with its reason and the old path stays.

Parameters: ``map_yaml`` (default: the shipped Port of Los Angeles map), ``start`` and
``goal`` ([x, y] in metres, map frame), ``safety_distance_m`` (d_s, 72), ``max_waypoint_spacing_m``
(100; 0 = off), ``frame_id`` (``map``).
"""

import sys
from typing import List, Optional

from geometry_msgs.msg import PoseStamped
from nav_msgs.msg import OccupancyGrid, Path
from rclpy.node import Node
from usv_msgs_py import names
from usv_msgs_py.domain import WaypointPath
from usv_msgs_py.ros import convert, qos
from usv_msgs_py.ros.executor import run_node
from usv_msgs_py.ros.params import declare, ParameterError
from usv_planner.map_io import load_map, MapError
from usv_planner.maps import DEFAULT_MAP
from usv_planner.planner import Planner, PlannerConfig, PlanningError


class PlannerNode(Node):
    """Publishes the planned path and the map; replans on /goal_pose."""

    def __init__(self, **node_kwargs) -> None:
        """Declare parameters, load the map, plan; raise on bad input (main exits 2)."""
        super().__init__('planner_node', **node_kwargs)
        self.map_yaml = declare(self, 'map_yaml', DEFAULT_MAP, 'nav2 map YAML file')
        self.start = list(declare(self, 'start', [1961.0, 2490.0], 'start [x, y] m, map frame'))
        self.goal = list(declare(self, 'goal', [1664.0, 3859.0], 'goal [x, y] m, map frame'))
        d_s = declare(self, 'safety_distance_m', 72.0, 'safety circle radius d_s [m]', 0.0, 1e4)
        spacing = declare(self, 'max_waypoint_spacing_m', 100.0,
                          'longest waypoint segment [m], 0 = off', 0.0, 1e5)
        self.frame_id = declare(self, 'frame_id', names.FRAME_MAP, 'frame of map and path')
        search = declare(self, 'search', 'jps', 'jps (jump point search) or astar (reference)')
        for name in ('start', 'goal'):
            if len(getattr(self, name)) != 2:
                raise ParameterError(f"parameter '{name}': expected [x, y], got "
                                     f'{getattr(self, name)}')
        try:
            self.config = PlannerConfig(float(d_s), float(spacing), str(search))
        except ValueError as exc:
            raise ParameterError(f'parameter: {exc}') from None
        self.harbor = load_map(self.map_yaml)
        # Clearance, mask and jump tables are kept: a /goal_pose replan pays for the search.
        self.planner = Planner(self.harbor)
        self._pending_goal: Optional[List[float]] = None
        self.path_pub = self.create_publisher(Path, names.TOPIC_PATH, qos.LATCHED)
        self.map_pub = self.create_publisher(OccupancyGrid, names.TOPIC_MAP, qos.LATCHED)
        self.create_subscription(PoseStamped, names.TOPIC_GOAL_POSE, self._on_goal_pose,
                                 qos.GOAL)
        self.path = self._plan(self.goal)
        stamp = self.get_clock().now().nanoseconds
        self.map_pub.publish(convert.occupancy_grid(self.harbor.occupancy,
                                                    self.harbor.resolution,
                                                    self.harbor.origin, stamp, self.frame_id))
        self._publish_path()

    def _plan(self, goal: List[float]) -> WaypointPath:
        plan = self.planner.plan(tuple(self.start), tuple(goal), self.config)
        self.last_plan = plan
        self.get_logger().info(
            f'planned {len(plan.waypoints)} waypoints, {plan.path_length_m:.1f} m '
            f'({plan.expanded} jump points expanded, {plan.plan_time_s * 1e3:.1f} ms: search '
            f'{plan.search_time_s * 1e3:.1f} ms)')
        return WaypointPath.from_points(plan.waypoints)

    def _publish_path(self) -> None:
        stamp = self.get_clock().now().nanoseconds
        path = WaypointPath(self.path.points, stamp)
        self.path_pub.publish(convert.waypoints_to_path(path, self.frame_id))

    def _on_goal_pose(self, msg: PoseStamped) -> None:
        self._pending_goal = [msg.pose.position.x, msg.pose.position.y]
        self._replan_pending()

    def _replan_pending(self) -> None:
        goal, self._pending_goal = self._pending_goal, None
        if goal is None:
            return
        try:
            self.path = self._plan(goal)
        except PlanningError as exc:
            self.get_logger().warning(f'goal ({goal[0]:.1f}, {goal[1]:.1f}) refused, keeping '
                                      f'the old path: {exc}')
            return
        self.goal = goal
        self._publish_path()


def main(args: Optional[List[str]] = None) -> int:
    """Run the planner node until shutdown; exit 2 on bad parameters or map."""
    return run_node('planner_node', PlannerNode, args, errors=(MapError, PlanningError))


if __name__ == '__main__':
    sys.exit(main())
