"""Every core module of usv_planner imports without rclpy or any message package."""

import os
import subprocess
import sys

import usv_planner

BLOCKER = """
import importlib.abc, sys
ROS = ('rclpy', 'rosidl_runtime_py', 'builtin_interfaces', 'std_msgs', 'geometry_msgs',
       'nav_msgs', 'sensor_msgs', 'visualization_msgs', 'rosgraph_msgs', 'tf2_msgs')
class Block(importlib.abc.MetaPathFinder):
    def find_spec(self, name, path=None, target=None):
        if name.split('.')[0] in ROS:
            raise ImportError('core module imported ROS package ' + name)
sys.meta_path.insert(0, Block())
import importlib
for m in sys.argv[1:]:
    importlib.import_module(m)
"""


def core_modules():
    root = os.path.dirname(usv_planner.__file__)
    out = []
    for folder, _, files in os.walk(root):
        rel = os.path.relpath(folder, os.path.dirname(root))
        if os.sep + 'ros' in os.sep + rel + os.sep and rel.split(os.sep)[-1] == 'ros':
            continue
        for f in files:
            if f.endswith('.py') and not f.endswith('_node.py'):
                mod = os.path.join(rel, f[:-3]).replace(os.sep, '.')
                out.append(mod[:-len('.__init__')] if mod.endswith('.__init__') else mod)
    return sorted(out)


def test_core_modules_do_not_import_ros():
    modules = core_modules()
    assert 'usv_planner' in modules
    proc = subprocess.run([sys.executable, '-c', BLOCKER] + modules, capture_output=True,
                          text=True, timeout=120)
    assert proc.returncode == 0, proc.stderr
