"""
How a viewer draws a run, in one place: colours and sizes of every marker the nodes publish.

The publishers (:mod:`usv_msgs_py.ros.convert`), the shipped Foxglove/Lichtblick layout
(``usv_sim/foxglove/usv_layout.json``, checked against these values by a test), the bag
analyzer (which reads the EAW weights back from the sphere sizes) and the viewer system test
(which counts pixels by these colours) all use them. Colours are RGBA in [0, 1].
"""

from typing import Tuple

Rgba = Tuple[float, float, float, float]

USV_COLORS: Tuple[Rgba, ...] = (
    (0.12, 0.47, 0.71, 1.0), (1.0, 0.5, 0.05, 1.0), (0.17, 0.63, 0.17, 1.0),
    (0.58, 0.4, 0.74, 1.0), (0.55, 0.34, 0.29, 1.0), (0.89, 0.47, 0.76, 1.0))
"""Colour of the k-th USV of a team (matplotlib's tab10): its pose arrow, trail and plots."""

TRAIL_SHADE = 0.6
"""A trail is its USV's colour darkened to this fraction: the vessel's arrow stands out on it."""

TRAIL_WIDTH_M = 4.0
"""Width of a USV's trail line [m]."""

TRAIL_Z_M = 0.5
"""Height of the trails [m]: above the planned path (z = 0), so a leader's track on its path
shows; the map lies below both (:data:`usv_msgs_py.ros.convert.MAP_Z_M`)."""

OBSTACLE_COLOR: Rgba = (0.9, 0.1, 0.1, 1.0)
"""The moving obstacles' arrows (true pose)."""

FOV_COLOR: Rgba = (0.0, 0.75, 0.85, 1.0)
"""The FOV circle of radius d about each USV."""

REPEL_COLOR: Rgba = (1.0, 0.85, 0.0, 1.0)
"""The repulsion circle of radius d_repel about each USV."""

CIRCLE_WIDTH_M = 3.0
"""Line width of the FOV and repulsion circles [m]."""

EAW_COLOR: Rgba = (0.85, 0.1, 0.85, 1.0)
"""The EAW repulsion points m_{k,0..Z} (Eq. 8)."""

EAW_POINT_DIAMETER_M = (8.0, 24.0)
"""Diameter of an EAW point [m] at weight share 0 and 1 (the share is w / max w)."""

EAW_POINT_HEIGHT_M = 1.0
"""Height of an EAW point's disc [m]: flat, so the obstacle's arrow (8 m high) is drawn over
the disc of its detected position."""


def usv_color(index: int) -> Rgba:
    """Return the colour of the ``index``-th USV of the team (0-based; the palette repeats)."""
    return USV_COLORS[index % len(USV_COLORS)]


def trail_color(index: int) -> Rgba:
    """Return the trail colour of the ``index``-th USV (its colour x :data:`TRAIL_SHADE`)."""
    r, g, b, a = usv_color(index)
    return (r * TRAIL_SHADE, g * TRAIL_SHADE, b * TRAIL_SHADE, a)


def eaw_diameter(share: float) -> float:
    """Return the diameter [m] of an EAW point whose weight is ``share`` of the largest."""
    small, large = EAW_POINT_DIAMETER_M
    return small + (large - small) * min(max(float(share), 0.0), 1.0)


def eaw_share(diameter_m: float) -> float:
    """Return the weight share of an EAW point of ``diameter_m`` (the inverse of the above)."""
    small, large = EAW_POINT_DIAMETER_M
    return (float(diameter_m) - small) / (large - small)


def css(color: Rgba) -> str:
    """Return a colour as the ``#rrggbbaa`` string layouts use."""
    return '#' + ''.join(f'{round(c * 255):02x}' for c in color)
