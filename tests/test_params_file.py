"""A parameter file (usv-tune's) is a ROS 2 parameter file that the guidance node reads as is."""

import subprocess
import sys

from usv_sim.sim.scenario import write_params_file

PROBE = """
import sys
import rclpy
from rclpy.node import Node
rclpy.init(args=['--ros-args', '--params-file', sys.argv[1]])
node = Node('guidance_node', namespace='/usv_2')
eta = node.declare_parameter('eta_2', 0.5).value
z = node.declare_parameter('z_points', 5).value
r = node.declare_parameter('guard.radius_m', 30.0).value
print(eta, z, r)
node.destroy_node()
rclpy.shutdown()
"""


def test_a_node_reads_the_parameter_file_with_params_file(tmp_path, ros_env):
    f = tmp_path / 'params.yaml'
    write_params_file(str(f), {'eta_2': 0.0312, 'z_points': 7, 'guard.radius_m': 24.5},
                      'usv-tune: a comment line')
    out = subprocess.run([sys.executable, '-c', PROBE, str(f)], env=ros_env, check=True,
                         capture_output=True, text=True, timeout=60).stdout.split()
    assert out == ['0.0312', '7', '24.5']
