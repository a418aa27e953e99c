"""ROS 2 adapters of the message contract: QoS profiles and message conversions."""
