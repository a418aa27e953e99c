"""Print the sim time [s] of each /clock message, one per line (a probe for the link tests)."""

import rclpy
from rclpy.node import Node
from rosgraph_msgs.msg import Clock
from usv_msgs_py.ros import qos


def main():
    rclpy.init()
    node = Node('clock_watch')
    node.create_subscription(
        Clock, '/clock',
        lambda m: print(f'{m.clock.sec + m.clock.nanosec * 1e-9:.3f}', flush=True), qos.CLOCK)
    try:
        rclpy.spin(node)
    except (KeyboardInterrupt, rclpy.executors.ExternalShutdownException):
        pass


if __name__ == '__main__':
    main()
