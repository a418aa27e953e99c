"""
QoS profiles of the graph, chosen once, on purpose.

* ``LATCHED``: map and plan, as nav2's map_server does: reliable, transient local, keep last 1,
  so a subscriber that joins late (Foxglove, a restarted guidance node) still gets them.
* ``TICK`` (publishers) and ``LOCKSTEP`` (subscribers): odometry, detections, commands,
  diagnostics, markers, safety: one message per tick. Reliable, because the lockstep simulator
  waits for each tick's command and the recorder must not lose a sample; keep last 100, so a
  subscriber (the recorder) may fall up to 100 ticks (10 s at dt = 0.1 s) behind, or a link be
  out that long, without a loss (DDS repairs it from the writer's history), while the loop itself
  never has more than one tick in flight. The *publishers* offer transient local: a subscriber
  that matches late (discovery across hosts takes longer than the simulator's graph check, a
  recorder restarted, a link back after an outage long enough for DDS to drop the match) and
  asks for transient local receives up to those 100 samples it missed. The recorder asks for
  it (usv_msgs_py.ros.discovery), so it loses nothing that was published, even the first
  command of a node whose writer had not yet matched it (CI saw exactly that miss once).
  Controllers subscribe volatile (``LOCKSTEP``), which a transient-local writer also matches:
  they never receive a stale tick, since an old observation or command is worthless to them.
* Reviewed for lossy radio links (tests/test_links.py): nothing is best effort. In lockstep
  every per-tick sample is on the critical path (a lost observation or command would stall the
  tick until the simulator's re-send), and the recorder on the base station must lose nothing
  that reached it; the repair speed is a transport matter, set by config/fastdds_radio.xml
  (a 50 ms heartbeat), not by weakening these. Paced mode would tolerate best-effort
  odometry, but the same profile serves both modes and a late sample is still recorded.
* ``CLOCK``: like ``TICK``, reliable keep last 100, transient local: a recorder that matches
  late still gets tick 0's clock, and one that fell up to 100 ticks behind gets every tick's
  (with the 10 it once kept, a recorder stopped for the last 80 ticks of a run lost 60 clocks
  its writer no longer held); rclpy's time source subscribes best effort and volatile, which
  matches.
* ``GOAL``: ``/goal_pose``, reliable and volatile, keep last 10: any publisher matches it
  (Foxglove's publish tool offers volatile; a transient-local subscription would refuse it).
"""

from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy

LATCHED = QoSProfile(
    history=HistoryPolicy.KEEP_LAST, depth=1,
    reliability=ReliabilityPolicy.RELIABLE, durability=DurabilityPolicy.TRANSIENT_LOCAL)

LOCKSTEP_DEPTH = 100

TICK = QoSProfile(
    history=HistoryPolicy.KEEP_LAST, depth=LOCKSTEP_DEPTH,
    reliability=ReliabilityPolicy.RELIABLE, durability=DurabilityPolicy.TRANSIENT_LOCAL)

LOCKSTEP = QoSProfile(
    history=HistoryPolicy.KEEP_LAST, depth=LOCKSTEP_DEPTH,
    reliability=ReliabilityPolicy.RELIABLE, durability=DurabilityPolicy.VOLATILE)

CLOCK = QoSProfile(
    history=HistoryPolicy.KEEP_LAST, depth=LOCKSTEP_DEPTH,
    reliability=ReliabilityPolicy.RELIABLE, durability=DurabilityPolicy.TRANSIENT_LOCAL)

GOAL = QoSProfile(
    history=HistoryPolicy.KEEP_LAST, depth=10,
    reliability=ReliabilityPolicy.RELIABLE, durability=DurabilityPolicy.VOLATILE)
