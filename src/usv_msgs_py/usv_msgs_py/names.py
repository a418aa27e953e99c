"""
Topic names and frame ids of the graph, named once.

Nodes use these relative names, so each USV lives in its own namespace ``usv_<i>`` (a node in
namespace ``/usv_2`` resolves ``odom`` to ``/usv_2/odom``). A guidance node also listens to its
team mates, which live in other namespaces: for those :func:`peer_odom_topic` gives the fully
qualified name; nothing else in the project spells a topic out.
"""

FRAME_MAP = 'map'

# Relative names, resolved in the node's namespace.
TOPIC_MAP = 'map'
TOPIC_PATH = 'planner/path'
TOPIC_GOAL_POSE = 'goal_pose'
TOPIC_OBSTACLES = 'obstacles/odom'
TOPIC_ODOM = 'odom'
TOPIC_GROUND_TRUTH = 'ground_truth'
TOPIC_NAV_ERROR = 'nav_error'
TOPIC_DETECTIONS = 'detections'
TOPIC_CMD_VEL = 'cmd_vel'
TOPIC_POSE = 'pose'
TOPIC_DIAGNOSTICS = 'guidance/diagnostics'
TOPIC_MARKERS = 'markers'
TOPIC_TRAIL = 'trail'
TOPIC_SAFETY = 'safety'
TOPIC_CLOCK = '/clock'
TOPIC_TF = '/tf'
TOPIC_SIM_STATUS = 'sim/status'
TOPIC_CMD_APPLIED = 'cmd_applied'
TOPIC_OBSTACLE_MARKERS = 'obstacles/markers'


def usv_namespace(usv_id: int) -> str:
    """Return the namespace of USV ``usv_id``, ``usv_<i>`` (relative)."""
    return f'usv_{int(usv_id)}'


def base_link_frame(usv_id: int) -> str:
    """Return the body frame id of USV ``usv_id``, ``usv_<i>/base_link``."""
    return f'usv_{int(usv_id)}/base_link'


def ground_truth_frame(usv_id: int) -> str:
    """Return the frame id of USV ``usv_id``'s true pose, ``usv_<i>/ground_truth``."""
    return f'usv_{int(usv_id)}/ground_truth'


def obstacle_frame(obstacle_id: int) -> str:
    """Return the frame id of moving obstacle ``obstacle_id``, ``obstacle_<k>``."""
    return f'obstacle_{int(obstacle_id)}'


def usv_topic(usv_id: int, name: str) -> str:
    """Return the relative name of topic ``name`` of USV ``usv_id`` (``usv_<i>/<name>``)."""
    return f'{usv_namespace(usv_id)}/{name}'


def peer_odom_topic(usv_id: int) -> str:
    """Return the fully qualified odometry topic of a team mate, ``/usv_<i>/odom``."""
    return '/' + usv_topic(usv_id, TOPIC_ODOM)
