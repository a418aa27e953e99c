"""Every core module of usv_guidance imports without rclpy or any message package."""

import os

import usv_guidance
from usv_msgs_py.purity import core_modules, ros_imports_of_core


def test_core_modules_do_not_import_ros():
    root = os.path.dirname(usv_guidance.__file__)
    assert 'usv_guidance' in core_modules(root)
    assert ros_imports_of_core(root) == ''
