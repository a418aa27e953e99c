"""
The check behind every package's "core modules are ROS-free" test, in one place.

A core module is every module of a package but ``*_node.py`` files and the ``ros``
subpackage. :func:`ros_imports_of_core` imports them all in a fresh interpreter whose import
system refuses rclpy and every message package, and reports what failed.
"""

import os
import subprocess
import sys
from typing import List

ROS_PACKAGES = ('rclpy', 'rosidl_runtime_py', 'builtin_interfaces', 'std_msgs', 'geometry_msgs',
                'nav_msgs', 'sensor_msgs', 'visualization_msgs', 'rosgraph_msgs', 'tf2_msgs',
                'rcl_interfaces')

_BLOCKER = """
import importlib, importlib.abc, sys
ROS = tuple(sys.argv[1].split(','))
class Block(importlib.abc.MetaPathFinder):
    def find_spec(self, name, path=None, target=None):
        if name.split('.')[0] in ROS:
            raise ImportError('core module imported ROS package ' + name)
sys.meta_path.insert(0, Block())
for m in sys.argv[2:]:
    importlib.import_module(m)
"""


def core_modules(package_dir: str) -> List[str]:
    """Return the dotted names of the core modules of the package at ``package_dir``."""
    base = os.path.dirname(os.path.abspath(package_dir))
    out = []
    for folder, dirs, files in os.walk(package_dir):
        dirs[:] = [d for d in dirs if d not in ('ros', '__pycache__')]
        rel = os.path.relpath(folder, base)
        for f in files:
            if f.endswith('.py') and not f.endswith('_node.py'):
                mod = os.path.join(rel, f[:-3]).replace(os.sep, '.')
                out.append(mod[:-len('.__init__')] if mod.endswith('.__init__') else mod)
    return sorted(out)


def ros_imports_of_core(package_dir: str) -> str:
    """Import every core module with ROS blocked; return the errors ('' when none)."""
    proc = subprocess.run(
        [sys.executable, '-c', _BLOCKER, ','.join(ROS_PACKAGES)] + core_modules(package_dir),
        capture_output=True, text=True, timeout=300)
    return '' if proc.returncode == 0 else proc.stderr
