"""Every core module of usv_planner imports without rclpy or any message package."""

import os

from usv_msgs_py.purity import core_modules, ros_imports_of_core
import usv_planner


def test_core_modules_do_not_import_ros():
    root = os.path.dirname(usv_planner.__file__)
    assert 'usv_planner' in core_modules(root)
    assert ros_imports_of_core(root) == ''
