"""Maps shipped with usv_planner (nav2 map_server format); see ATTRIBUTION.md."""

import os

MAP_DIR = os.path.dirname(os.path.abspath(__file__))
DEFAULT_MAP = os.path.join(MAP_DIR, 'la_harbor.yaml')
