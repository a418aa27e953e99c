"""
Harbor maps in nav2 map_server's format: a YAML file beside a PGM or PNG image.

The fields mean what nav2 map_server gives them (``nav2_map_server/src/map_io.cpp``):

* ``image``: image path, relative to the YAML file's folder unless absolute;
* ``resolution``: metres per pixel (> 0);
* ``origin``: [x, y, yaw] of the lower-left pixel's corner in the map frame [m, m, rad];
* ``negate``: 0 or 1; with 0, white is free and black occupied;
* ``occupied_thresh``, ``free_thresh``: in [0, 1], free < occupied; a pixel of shade s (the
  mean of its colour channels, 0..255) has occupancy p = (255 - s) / 255 (or s / 255 negated);
  p > occupied_thresh is occupied (100), p < free_thresh free (0), else unknown (-1);
* ``mode`` (optional): ``trinary`` (default), ``scale`` (between the thresholds,
  99 (p - free) / (occupied - free)) or ``raw`` (the shade itself); a pixel whose alpha is not
  opaque is unknown in ``trinary`` and ``scale``.

The grid is stored as nav2's OccupancyGrid stores it: row 0 is the image's bottom row, so map y
grows with the row index, and cell (row, col) has its centre at
origin + R(yaw) [(col + 0.5) res, (row + 0.5) res].
"""

from dataclasses import dataclass
import math
import os
from typing import Optional, Tuple

import numpy as np
import yaml

_FIELDS = {'image', 'resolution', 'origin', 'negate', 'occupied_thresh', 'free_thresh', 'mode'}
_MODES = ('trinary', 'scale', 'raw')


class MapError(ValueError):
    """A map file that cannot be loaded; the message names the file and the field."""


@dataclass(frozen=True)
class HarborMap:
    """
    An occupancy grid in the map frame.

    :ivar occupancy: int8 array (rows, cols): 0 free, 100 occupied, -1 unknown (1..99 in scale
        mode); row 0 = image bottom.
    :ivar resolution: cell size [m].
    :ivar origin: (x [m], y [m], yaw [rad]) of the corner of cell (0, 0).
    :ivar source: the YAML path it came from ('' when built in memory).
    """

    occupancy: np.ndarray
    resolution: float
    origin: Tuple[float, float, float] = (0.0, 0.0, 0.0)
    source: str = ''

    @property
    def shape(self) -> Tuple[int, int]:
        """(rows, cols) of the grid."""
        return self.occupancy.shape

    @property
    def water(self) -> np.ndarray:
        """Boolean mask of free cells (occupancy 0); unknown cells count as not water."""
        return self.occupancy == 0

    def world_to_cell(self, x: float, y: float) -> Optional[Tuple[int, int]]:
        """Return (row, col) of the cell holding point (x, y) [m], or None off the map."""
        fx, fy = self.world_to_grid(x, y)
        col, row = math.floor(fx), math.floor(fy)
        rows, cols = self.shape
        if 0 <= row < rows and 0 <= col < cols:
            return row, col
        return None

    def world_to_grid(self, x: float, y: float) -> Tuple[float, float]:
        """Return continuous grid coordinates (col, row) in cells of the point (x, y) [m]."""
        ox, oy, yaw = self.origin
        dx, dy = x - ox, y - oy
        c, s = math.cos(yaw), math.sin(yaw)
        return ((c * dx + s * dy) / self.resolution, (-s * dx + c * dy) / self.resolution)

    def cell_to_world(self, row: float, col: float) -> Tuple[float, float]:
        """Return the map-frame centre (x, y) [m] of cell (row, col)."""
        ox, oy, yaw = self.origin
        gx, gy = (col + 0.5) * self.resolution, (row + 0.5) * self.resolution
        c, s = math.cos(yaw), math.sin(yaw)
        return (ox + c * gx - s * gy, oy + s * gx + c * gy)


def _field_error(path: str, field: str, what: str) -> MapError:
    return MapError(f'{path}: field {field!r}: {what}')


def _number(doc: dict, path: str, field: str, lo: float, hi: float,
            lo_open: bool = False) -> float:
    value = doc[field]
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise _field_error(path, field, f'expected a number, got {value!r}')
    value = float(value)
    if not math.isfinite(value) or value < lo or value > hi or (lo_open and value == lo):
        bound = '(' if lo_open else '['
        raise _field_error(path, field, f'{value} is out of range {bound}{lo}, {hi}]')
    return value


def load_map(yaml_path: str) -> HarborMap:
    """
    Load a nav2 map_server map (YAML + image).

    :param yaml_path: path of the YAML file.
    :raises MapError: missing or unreadable file, unknown or missing field, wrong type or range,
        an image that does not decode.
    """
    path = str(yaml_path)
    if not os.path.isfile(path):
        raise MapError(f'{path}: no such map file')
    try:
        with open(path, 'r', encoding='utf-8') as f:
            doc = yaml.safe_load(f)
    except (OSError, UnicodeDecodeError, yaml.YAMLError) as exc:
        raise MapError(f'{path}: not a readable YAML file ({exc.__class__.__name__})') from None
    if not isinstance(doc, dict):
        raise MapError(f'{path}: expected a mapping of map fields, got {type(doc).__name__}')
    unknown = sorted(set(doc) - _FIELDS)
    if unknown:
        raise _field_error(path, unknown[0], 'unknown field')
    for field in ('image', 'resolution', 'origin', 'negate', 'occupied_thresh', 'free_thresh'):
        if field not in doc:
            raise _field_error(path, field, 'missing')
    if not isinstance(doc['image'], str) or not doc['image']:
        raise _field_error(path, 'image', f'expected a file name, got {doc["image"]!r}')
    resolution = _number(doc, path, 'resolution', 0.0, 1e6, lo_open=True)
    origin = doc['origin']
    if (not isinstance(origin, (list, tuple)) or len(origin) != 3
            or any(isinstance(v, bool) or not isinstance(v, (int, float))
                   or not math.isfinite(float(v)) for v in origin)):
        raise _field_error(path, 'origin', f'expected [x, y, yaw] of finite numbers, got '
                           f'{origin!r}')
    negate = doc['negate']
    if isinstance(negate, bool) or negate not in (0, 1):
        raise _field_error(path, 'negate', f'expected 0 or 1, got {negate!r}')
    occupied = _number(doc, path, 'occupied_thresh', 0.0, 1.0)
    free = _number(doc, path, 'free_thresh', 0.0, 1.0)
    if not free < occupied:
        raise _field_error(path, 'free_thresh',
                           f'{free} must be below occupied_thresh {occupied}')
    mode = doc.get('mode', 'trinary')
    if mode not in _MODES:
        raise _field_error(path, 'mode', f'expected one of {", ".join(_MODES)}, got {mode!r}')
    image_path = doc['image']
    if not os.path.isabs(image_path):
        image_path = os.path.join(os.path.dirname(os.path.abspath(path)), image_path)
    occupancy = occupancy_from_image(_read_image(path, image_path), bool(negate), occupied,
                                     free, mode)
    if not (occupancy == 0).any():
        raise _field_error(path, 'image', f'{image_path} has no free (water) cell with these '
                           'thresholds: nothing to plan on')
    return HarborMap(occupancy=occupancy, resolution=resolution,
                     origin=tuple(float(v) for v in origin), source=os.path.abspath(path))


def _read_image(yaml_path: str, image_path: str) -> np.ndarray:
    """Return the image as a float array (rows, cols, channels) in 0..255, row 0 = top."""
    from PIL import Image, UnidentifiedImageError

    if not os.path.isfile(image_path):
        raise _field_error(yaml_path, 'image', f'no such image file {image_path}')
    try:
        with Image.open(image_path) as img:
            img.load()
            if img.mode in ('L', 'LA', 'RGB', 'RGBA'):
                arr = np.asarray(img)
            elif img.mode in ('I;16', 'I', 'F', '1', 'P'):
                arr = np.asarray(img.convert('RGBA' if img.mode == 'P' else 'L'))
            else:
                arr = np.asarray(img.convert('RGB'))
    except (OSError, UnidentifiedImageError, ValueError) as exc:
        raise _field_error(yaml_path, 'image',
                           f'cannot decode {image_path} ({exc.__class__.__name__})') from None
    if arr.ndim == 2:
        arr = arr[:, :, None]
    if arr.size == 0:
        raise _field_error(yaml_path, 'image', f'{image_path} is empty')
    return arr.astype(np.float64)


def occupancy_from_image(pixels: np.ndarray, negate: bool, occupied_thresh: float,
                         free_thresh: float, mode: str = 'trinary') -> np.ndarray:
    """
    Convert image pixels to an occupancy grid as nav2 map_server does.

    :param pixels: (rows, cols, channels) in 0..255, row 0 = image top; with 2 or 4 channels
        the last is alpha.
    :returns: int8 (rows, cols), row 0 = image bottom.
    """
    channels = pixels.shape[2]
    has_alpha = channels in (2, 4)
    colour = pixels[:, :, :channels - 1] if has_alpha else pixels
    shade = colour.mean(axis=2)
    if mode == 'raw':
        grid = shade.astype(np.int16)
        grid = np.where(grid > 100, -1, grid)
    else:
        occ = shade / 255.0 if negate else (255.0 - shade) / 255.0
        grid = np.full(shade.shape, -1, dtype=np.int16)
        if mode == 'scale':
            scaled = np.rint(99.0 * (occ - free_thresh) / (occupied_thresh - free_thresh))
            grid = scaled.astype(np.int16)
        grid[occ > occupied_thresh] = 100
        grid[occ < free_thresh] = 0
        if mode == 'trinary':
            mid = (occ <= occupied_thresh) & (occ >= free_thresh)
            grid[mid] = -1
        if has_alpha:
            grid[pixels[:, :, -1] < 255.0] = -1
    return np.ascontiguousarray(np.flipud(grid).astype(np.int8))
