"""
Print the sim time [s] since tick 0 of each /clock message, one per line (a probe for the link
tests; the scenarios there start at the default start_time).
"""

import rclpy
from rclpy.node import Node
from rosgraph_msgs.msg import Clock
from usv_msgs_py.ros import qos
from usv_sim.sim.scenario import DEFAULT_START_TIME, parse_start_time

T0_NS = parse_start_time(DEFAULT_START_TIME)


def main():
    rclpy.init()
    node = Node('clock_watch')
    node.create_subscription(
        Clock, '/clock',
        lambda m: print(f'{(m.clock.sec * 10 ** 9 + m.clock.nanosec - T0_NS) * 1e-9:.3f}',
                        flush=True), qos.CLOCK)
    try:
        rclpy.spin(node)
    except (KeyboardInterrupt, rclpy.executors.ExternalShutdownException):
        pass


if __name__ == '__main__':
    main()
