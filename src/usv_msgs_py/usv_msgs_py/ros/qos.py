"""
QoS profiles of the graph, chosen once, on purpose.

* ``LATCHED``: map and plan, as nav2's map_server does: reliable, transient local, keep last 1,
  so a subscriber that joins late (Foxglove, a restarted guidance node) still gets them.
* ``LOCKSTEP``: odometry, detections, commands and diagnostics. Reliable, because the lockstep
  simulator waits for each tick's command and the recorder must not lose a sample; volatile,
  because a stale tick is worthless to a controller; keep last 100, so a subscriber (the
  recorder) may fall up to 100 ticks (10 s at dt = 0.1 s) behind without a loss while the loop
  itself never has more than one tick in flight.
* ``CLOCK``: reliable keep last 10; rclpy's time source subscribes best effort, which matches.
* ``GOAL``: ``/goal_pose``, reliable and volatile, keep last 10: any publisher matches it
  (Foxglove's publish tool offers volatile; a transient-local subscription would refuse it).
"""

from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy

LATCHED = QoSProfile(
    history=HistoryPolicy.KEEP_LAST, depth=1,
    reliability=ReliabilityPolicy.RELIABLE, durability=DurabilityPolicy.TRANSIENT_LOCAL)

LOCKSTEP_DEPTH = 100

LOCKSTEP = QoSProfile(
    history=HistoryPolicy.KEEP_LAST, depth=LOCKSTEP_DEPTH,
    reliability=ReliabilityPolicy.RELIABLE, durability=DurabilityPolicy.VOLATILE)

CLOCK = QoSProfile(
    history=HistoryPolicy.KEEP_LAST, depth=10,
    reliability=ReliabilityPolicy.RELIABLE, durability=DurabilityPolicy.VOLATILE)

GOAL = QoSProfile(
    history=HistoryPolicy.KEEP_LAST, depth=10,
    reliability=ReliabilityPolicy.RELIABLE, durability=DurabilityPolicy.VOLATILE)
