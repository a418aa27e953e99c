"""Every core module of usv_sim imports without rclpy or any message package."""

import os

from usv_msgs_py.purity import core_modules, ros_imports_of_core
import usv_sim


def test_core_modules_do_not_import_ros():
    root = os.path.dirname(usv_sim.__file__)
    assert 'usv_sim' in core_modules(root)
    assert ros_imports_of_core(root) == ''
