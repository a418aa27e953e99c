"""Map loading follows nav2 map_server's semantics and refuses bad files by field."""

import os

import numpy as np
from PIL import Image
import pytest
from usv_planner.map_io import load_map, MapError, occupancy_from_image
from usv_planner.maps import DEFAULT_MAP

GOOD = ('image: {image}\nresolution: 2.0\norigin: [10.0, -4.0, 0.0]\nnegate: 0\n'
        'occupied_thresh: 0.65\nfree_thresh: 0.196\n')


def write_map(tmp_path, pixels, text=GOOD, name='m.png'):
    Image.fromarray(np.asarray(pixels, dtype=np.uint8)).save(tmp_path / name)
    path = tmp_path / 'm.yaml'
    path.write_text(text.format(image=name))
    return str(path)


def test_shipped_map_is_the_paper_resolution_and_mostly_real_water():
    harbor = load_map(DEFAULT_MAP)
    assert harbor.resolution == 3.6
    rows, cols = harbor.shape
    assert 1800 <= rows <= 2000 and 1100 <= cols <= 1300
    water = harbor.water.mean()
    assert 0.3 < water < 0.7  # a harbor: land and water both
    assert set(np.unique(harbor.occupancy)) <= {0, 100}


def test_row_zero_is_the_image_bottom_and_cells_map_to_metres(tmp_path):
    pixels = np.full((4, 3), 254)
    pixels[0, 0] = 0  # image top-left: land
    harbor = load_map(write_map(tmp_path, pixels))
    assert harbor.occupancy[3, 0] == 100 and harbor.occupancy[0, 0] == 0
    # cell (row 3, col 0) centre: origin + (0.5, 3.5) * 2 m
    assert harbor.cell_to_world(3, 0) == (11.0, 3.0)
    assert harbor.world_to_cell(11.0, 3.0) == (3, 0)
    assert harbor.world_to_cell(9.9, 0.0) is None


def test_thresholds_negate_alpha_and_modes_match_nav2():
    shades = np.array([[0, 100, 200, 254]], dtype=float)[:, :, None]
    # p = (255 - s) / 255 = 1.0, 0.61, 0.216, 0.004
    assert occupancy_from_image(shades, False, 0.65, 0.196).tolist() == [[100, -1, -1, 0]]
    assert occupancy_from_image(shades, False, 0.6, 0.25).tolist() == [[100, 100, 0, 0]]
    # negated: p = s / 255
    assert occupancy_from_image(shades, True, 0.65, 0.196).tolist() == [[0, -1, 100, 100]]
    scale = occupancy_from_image(shades, False, 0.65, 0.196, 'scale')
    assert scale[0, 0] == 100 and scale[0, 3] == 0 and 0 < scale[0, 1] < 100
    rgba = np.array([[[254, 254, 254, 255], [254, 254, 254, 0]]], dtype=float)
    assert occupancy_from_image(rgba, False, 0.65, 0.196).tolist() == [[0, -1]]
    raw = occupancy_from_image(np.array([[[0], [50], [200]]], dtype=float), False, 0.65,
                               0.196, 'raw')
    assert raw.tolist() == [[0, 50, -1]]


@pytest.mark.parametrize('text, field', [
    (GOOD.replace('resolution: 2.0', 'resolution: -1'), 'resolution'),
    (GOOD.replace('resolution: 2.0', 'resolution: fast'), 'resolution'),
    (GOOD.replace('negate: 0', 'negate: 2'), 'negate'),
    (GOOD.replace('origin: [10.0, -4.0, 0.0]', 'origin: [1, 2]'), 'origin'),
    (GOOD.replace('occupied_thresh: 0.65', 'occupied_thresh: 1.5'), 'occupied_thresh'),
    (GOOD.replace('free_thresh: 0.196', 'free_thresh: 0.9'), 'free_thresh'),
    (GOOD + 'mode: fancy\n', 'mode'),
    (GOOD + 'colour: blue\n', 'colour'),
    (GOOD.replace('negate: 0\n', ''), 'negate'),
])
def test_bad_fields_are_named(tmp_path, text, field):
    path = write_map(tmp_path, np.full((3, 3), 254), text)
    with pytest.raises(MapError) as err:
        load_map(path)
    assert f"'{field}'" in str(err.value) and path in str(err.value)


def test_missing_and_unreadable_files(tmp_path):
    with pytest.raises(MapError, match='no such map file'):
        load_map(str(tmp_path / 'none.yaml'))
    path = write_map(tmp_path, np.full((3, 3), 254))
    os.remove(tmp_path / 'm.png')
    with pytest.raises(MapError, match="'image'.*no such image"):
        load_map(path)
    (tmp_path / 'm.png').write_bytes(b'not a png at all')
    with pytest.raises(MapError, match="'image'.*cannot decode"):
        load_map(path)
    (tmp_path / 'bad.yaml').write_text('image: [unclosed\n')
    with pytest.raises(MapError, match='not a readable YAML'):
        load_map(str(tmp_path / 'bad.yaml'))
    (tmp_path / 'list.yaml').write_text('- 1\n- 2\n')
    with pytest.raises(MapError, match='expected a mapping'):
        load_map(str(tmp_path / 'list.yaml'))
