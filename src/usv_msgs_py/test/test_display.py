"""The display constants: colour strings for layouts, the EAW size code and its inverse."""

import pytest
from usv_msgs_py import display


def test_css_colour_strings_and_the_palette():
    assert display.css((1.0, 0.5, 0.05, 1.0)) == '#ff800dff'
    assert display.css((0.0, 0.0, 0.0, 0.0)) == '#00000000'
    assert display.usv_color(0) == display.usv_color(len(display.USV_COLORS))  # repeats
    r, g, b, a = display.usv_color(2)
    assert display.trail_color(2) == (r * display.TRAIL_SHADE, g * display.TRAIL_SHADE,
                                      b * display.TRAIL_SHADE, a)
    assert len(set(display.USV_COLORS)) == len(display.USV_COLORS)


@pytest.mark.parametrize('share', [0.0, 0.125, 0.5, 1.0])
def test_eaw_size_encodes_the_weight_share_and_reads_back(share):
    small, large = display.EAW_POINT_DIAMETER_M
    d = display.eaw_diameter(share)
    assert small <= d <= large and display.eaw_share(d) == pytest.approx(share)
    assert display.eaw_diameter(-1.0) == small and display.eaw_diameter(2.0) == large
