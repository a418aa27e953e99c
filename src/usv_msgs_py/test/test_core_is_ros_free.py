"""Every core module of usv_msgs_py imports without rclpy or any message package."""

import os

import usv_msgs_py
from usv_msgs_py.purity import core_modules, ros_imports_of_core


def test_core_modules_do_not_import_ros():
    root = os.path.dirname(usv_msgs_py.__file__)
    assert 'usv_msgs_py' in core_modules(root)
    assert ros_imports_of_core(root) == ''


def test_the_check_catches_a_core_module_that_imports_ros(tmp_path, monkeypatch):
    pkg = tmp_path / 'leaky'
    pkg.mkdir()
    (pkg / '__init__.py').write_text('')
    (pkg / 'core.py').write_text('from nav_msgs.msg import Odometry\n')
    (pkg / 'thing_node.py').write_text('import rclpy\n')  # node modules may import ROS
    path = str(tmp_path) + os.pathsep + os.environ.get('PYTHONPATH', '')
    monkeypatch.setenv('PYTHONPATH', path)
    assert core_modules(str(pkg)) == ['leaky', 'leaky.core']
    assert 'core module imported ROS package nav_msgs' in ros_imports_of_core(str(pkg))
