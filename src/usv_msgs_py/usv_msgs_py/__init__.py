"""
Message contract of the USV NGC stack.

The top-level modules (:mod:`domain`, :mod:`names`, :mod:`geometry`) are pure Python and are
what the cores import. The ROS adapters (QoS profiles and message conversions) live in the
:mod:`usv_msgs_py.ros` subpackage, which only node modules import.
"""
