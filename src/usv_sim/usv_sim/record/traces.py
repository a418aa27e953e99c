"""Run traces users can analyse: a CSV row per tick and vessel, and a JSON of the run's frame."""

import csv
import json
import math
import os
import re
from typing import Any, Dict, List, Optional, Sequence

import numpy as np
from usv_sim.sim.scenario import Scenario

FIELDS = ('t_s', 'kind', 'id', 'x_m', 'y_m', 'heading_rad', 'speed_mps')
"""The CSV's columns: time since the run's start [s]; ``usv`` or ``target``; the vessel's id;
its position in the run's local frame (x east, y north [m]); its heading as REP 103 yaw
(counter-clockwise from x [rad]); its speed [m/s]."""

FRAME = {'x': 'east [m]', 'y': 'north [m]',
         'heading': 'REP 103 yaw: counter-clockwise from x (east) [rad]'}
"""The frame of every trace, as its JSON states it."""


def trace_name(scenario: str, method: str, trial: Optional[int] = None) -> str:
    """Return a trace's file stem: ``<scenario>-<method>[-<trial>]`` (safe as a file name)."""
    parts = [scenario, method] + ([] if trial is None else [str(int(trial))])
    return '-'.join(re.sub(r'[^A-Za-z0-9_.]+', '_', p) for p in parts)


def scenario_meta(scenario: Scenario, method: str, trial: Optional[int],
                  origin_lat_lon: Optional[Sequence[float]] = None,
                  encounter_types: Optional[Sequence[str]] = None,
                  **extra: Any) -> Dict[str, Any]:
    """
    Return the JSON document of a run's trace (besides the frame and ids, added on writing).

    :param origin_lat_lon: the local frame's origin (lat, lon) [deg] where known (an imported
        encounter: the own ship's start); None for the harbor scenarios (a map frame).
    :param encounter_types: per target, its encounter type (trafficgen's classification).
    """
    types = list(encounter_types) if encounter_types is not None else [None] * len(
        scenario.obstacles)
    return dict({'scenario': scenario.name, 'method': method, 'trial': trial,
                 'origin': None if origin_lat_lon is None else {
                     'lat': float(origin_lat_lon[0]), 'lon': float(origin_lat_lon[1])},
                 'dt_s': scenario.dt_s, 'leader_id': scenario.leader_id,
                 'usvs': [{'id': u.usv_id, 'hull_radius_m': u.hull_radius_m}
                          for u in scenario.usvs],
                 'targets': [{'id': o.config.obstacle_id, 'hull_radius_m': o.hull_radius_m,
                              'encounter_type': types[k]}
                             for k, o in enumerate(scenario.obstacles)]}, **extra)


def _number(value: float) -> str:
    """Return a float as text that reads back to the same float (repr; nan, inf, -inf)."""
    return repr(float(value))


def write_trace(folder: str, name: str, arrays: Dict[str, np.ndarray], usv_ids: Sequence[int],
                obstacle_ids: Sequence[int], meta: Dict[str, Any]) -> List[str]:
    """
    Write ``folder/name.csv`` and ``folder/name.json``; return their paths.

    :param arrays: a run's arrays (:meth:`usv_sim.sim.runner.RunTrace.arrays`): times,
        positions, yaws, speeds of the USVs, positions, yaws and speeds of the targets.
    :param meta: what the JSON holds besides the frame (scenario, method, trial, origin,
        hull radii, encounter types, ...); ``frame`` and the vessels' ids are added.

    Rows are in time order; within a tick the USVs by id order given, then the targets. Floats
    are written so that they read back bit for bit (:func:`read_trace`).
    """
    os.makedirs(folder, exist_ok=True)
    t = np.asarray(arrays['times_s'], dtype=float)
    t = t - t[0] if t.size else t
    pos, yaw, spd = arrays['positions'], arrays['yaws'], arrays['speeds']
    opos = arrays['obstacles']
    oyaw, ospd = arrays['obstacle_yaws'], arrays['obstacle_speeds']
    csv_path = os.path.join(folder, f'{name}.csv')
    with open(csv_path, 'w', newline='', encoding='utf-8') as f:
        w = csv.writer(f)
        w.writerow(FIELDS)
        for k in range(len(t)):
            ts = _number(t[k])
            for j, vid in enumerate(usv_ids):
                w.writerow((ts, 'usv', int(vid), _number(pos[k, j, 0]), _number(pos[k, j, 1]),
                            _number(yaw[k, j]), _number(spd[k, j])))
            for j, vid in enumerate(obstacle_ids):
                w.writerow((ts, 'target', int(vid), _number(opos[k, j, 0]),
                            _number(opos[k, j, 1]), _number(oyaw[k, j]), _number(ospd[k, j])))
    doc = dict(meta, frame=FRAME, usv_ids=[int(i) for i in usv_ids],
               target_ids=[int(i) for i in obstacle_ids], ticks=int(len(t)))
    json_path = os.path.join(folder, f'{name}.json')
    with open(json_path, 'w', encoding='utf-8') as f:
        json.dump(doc, f, indent=1, allow_nan=False, default=_json_default)
    return [csv_path, json_path]


def _json_default(value: Any) -> Any:
    if isinstance(value, (np.integer, np.floating)):
        return value.item()
    raise TypeError(f'not JSON: {value!r}')


def read_trace(csv_path: str) -> Dict[str, Any]:
    """
    Read a trace CSV back into arrays.

    :returns: ``times_s`` (T,), and for ``usv`` and ``target`` each: ``ids`` (n,),
        ``positions`` (T, n, 2), ``headings`` and ``speeds`` (T, n).
    :raises ValueError: a file that is not a trace (its header or a row names the problem).
    """
    with open(csv_path, newline='', encoding='utf-8') as f:
        r = csv.reader(f)
        header = tuple(next(r, ()))
        if header != FIELDS:
            raise ValueError(f'{csv_path}: not a trace (header {",".join(header)!r})')
        rows = list(r)
    times: List[float] = []
    series: Dict[str, Dict[int, List[tuple]]] = {'usv': {}, 'target': {}}
    for n, row in enumerate(rows, start=2):
        if len(row) != len(FIELDS) or row[1] not in series:
            raise ValueError(f'{csv_path}: line {n}: not a trace row')
        t = float(row[0])
        if not times or t != times[-1]:
            times.append(t)
        series[row[1]].setdefault(int(row[2]), []).append(tuple(float(v) for v in row[3:]))
    out: Dict[str, Any] = {'times_s': np.array(times)}
    for kind, by_id in series.items():
        ids = list(by_id)
        data = np.array([by_id[i] for i in ids], dtype=float).reshape(len(ids), len(times), 4)
        out[kind] = {'ids': ids, 'positions': data[:, :, :2].transpose(1, 0, 2),
                     'headings': data[:, :, 2].T, 'speeds': data[:, :, 3].T}
    return out


def heading_to_course_deg(heading_rad: float) -> float:
    """Return the compass course (clockwise from north [deg], in [0, 360)) of a REP 103 yaw."""
    return (90.0 - math.degrees(heading_rad)) % 360.0
