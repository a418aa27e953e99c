"""
``usv-analyze``: the metrics and figures of recorded runs, from their bags alone.

    usv-analyze BAG [BAG ...] [--json] [--plots DIR] [--csv FILE]

Reads rosbag2 MCAP bags with rosbags (no ROS install needed), rebuilds each run (planned path,
per-USV poses and commands, obstacle ground truth, guidance diagnostics) and computes the
metrics of :mod:`usv_guidance.metrics`: the same fields, names and values as a ``usv-batch``
row, so a bag and a batch run compare directly. ``--plots DIR`` writes the paper-style figures;
bags of the same scenario (one per method) share the axes, like Figures 6 and 7. A file that is
not a bag of this project, or lacks a topic the metrics need, gives one line naming what is
missing and exit 2; a truncated bag (recorder killed) is analyzed up to its end, with a
warning.
"""

import argparse
import csv
from dataclasses import dataclass, field
import json
import math
import os
import sys
from typing import Callable, Dict, List, Optional

import numpy as np
from usv_guidance.metrics import open_water, ROW_FIELDS, run_metrics
from usv_msgs_py.display import eaw_share
from usv_msgs_py.geometry import quaternion_to_yaw
from usv_sim.record.rows import json_value, KEY_FIELDS

SPHERE = 2
"""visualization_msgs/Marker SPHERE (the analyzer reads bags without the message package)."""

DIAG_KEYS = {'w_s': 'w_s', 'cross_track_m': 'cross_track_m', 'cmd_speed': 'cmd_speed',
             'cmd_yaw_rate': 'cmd_yaw_rate'}


class BagError(ValueError):
    """A bag that cannot be analyzed; the message names the file and what is missing."""


@dataclass
class Run:
    """A run rebuilt from a bag."""

    bag: str
    status: dict
    path: np.ndarray
    usv_ids: List[int]
    arrays: Dict[str, np.ndarray]
    truncated: bool = False
    messages: Dict[str, int] = field(default_factory=dict)
    predictions: List[tuple] = field(default_factory=list)

    @property
    def scenario(self) -> str:
        """Return the scenario's name."""
        return self.status.get('scenario', '?')

    @property
    def method(self) -> str:
        """Return the method's name."""
        return self.status.get('method', '?')

    def row(self) -> Dict[str, object]:
        """Return the run's metrics as a usv-batch row."""
        a = self.arrays
        goal = a['times_s'][-1] if self.status.get('goal_reached') else None
        clearance = self.status.get('clearance_m')  # hull radii summed, (n, m); None: points
        m = run_metrics(a['times_s'], a['positions'], a['yaws'], a['obstacles'], self.path,
                        goal, float(self.status.get('collision_distance_m', 10.0)),
                        a['guard'], None if clearance is None else np.asarray(clearance,
                                                                              dtype=float),
                        land_of(self.status), self.status.get('hull_radius_m'))
        row = {'scenario': self.scenario, 'method': self.method,
               'trial': self.status.get('trial', 0), 'seed': self.status.get('seed', 0),
               'family': bool(self.status.get('family', False)),
               'guard': bool(np.nanmax(a['guard'], initial=0.0) > 0.0)}
        row.update({k: m[k] for k in ROW_FIELDS})
        return row


def land_of(status: dict) -> Optional[Callable[[np.ndarray], np.ndarray]]:
    """
    Return the signed distance from land of the run's map (``LandField.clearance``), or None.

    The map is the status's ``map_yaml`` (None there: open water), or, where that file is
    not on this machine or a bag recorded before the status named it, the shipped
    scenario's of that name; None (the land metrics NaN) when neither loads.
    """
    from usv_sim.sim.runner import cached_map
    from usv_sim.sim.scenario import load_scenario, ScenarioError

    def named() -> Optional[str]:
        return load_scenario(str(status.get('scenario', ''))).map_yaml

    sources = [lambda: status['map_yaml']] if 'map_yaml' in status else []
    for map_yaml in sources + [named]:
        try:
            _, land = cached_map(map_yaml())
        except (ScenarioError, OSError, ValueError):  # (MapError is a ValueError)
            continue
        return open_water if land is None else land.clearance
    return None


def load_run(path: str) -> Run:
    """
    Rebuild a run from a bag folder or .mcap file.

    :raises BagError: not readable as a bag, or a topic the metrics need is missing.
    """
    from usv_sim.record.bag import read_bag

    if not os.path.exists(path):
        raise BagError(f'{path}: no such bag')
    status, path_msg = None, None
    odom: Dict[int, Dict[int, tuple]] = {}
    truth: Dict[int, Dict[int, tuple]] = {}  # with navigation noise: odom is the estimate
    obstacles: Dict[int, Dict[int, tuple]] = {}
    diags: Dict[int, Dict[int, dict]] = {}
    predictions: List[tuple] = []
    counts: Dict[str, int] = {}
    truncated = False
    try:
        for m in read_bag(path):
            counts[m.topic] = counts.get(m.topic, 0) + 1
            if m.topic == '/sim/status':
                status = json.loads(m.msg.data)
            elif m.topic == '/planner/path' and path_msg is None:
                path_msg = m.msg
            elif m.topic.startswith('/usv_') and m.topic.endswith(('/odom', '/ground_truth')):
                uid = int(m.topic.split('/')[1][4:])
                st = m.msg.header.stamp
                q = m.msg.pose.pose.orientation
                into = odom if m.topic.endswith('/odom') else truth
                into.setdefault(uid, {})[st.sec * 1_000_000_000 + st.nanosec] = (
                    m.msg.pose.pose.position.x, m.msg.pose.pose.position.y,
                    quaternion_to_yaw(q.x, q.y, q.z, q.w), m.msg.twist.twist.linear.x)
            elif m.topic == '/obstacles/odom':
                oid = int(m.msg.child_frame_id.rsplit('_', 1)[-1])
                st = m.msg.header.stamp
                obstacles.setdefault(oid, {})[st.sec * 1_000_000_000 + st.nanosec] = (
                    m.msg.pose.pose.position.x, m.msg.pose.pose.position.y)
            elif m.topic.startswith('/usv_') and m.topic.endswith('/markers'):
                uid = int(m.topic.split('/')[1][4:])
                series: Dict[int, list] = {}
                for mk in m.msg.markers:
                    if mk.ns.endswith('/prediction') and mk.type == SPHERE:
                        # One sphere per EAW point, id k * 1000 + z, sized by its weight share.
                        series.setdefault(mk.id // 1000, []).append(
                            (mk.id % 1000, mk.pose.position.x, mk.pose.position.y,
                             eaw_share(mk.scale.x)))
                        st = mk.header.stamp
                for _, pts in sorted(series.items()):
                    pts.sort()
                    predictions.append((st.sec * 1_000_000_000 + st.nanosec, uid,
                                        np.array([[x, y] for _, x, y, _ in pts]),
                                        np.array([w for *_, w in pts])))
            elif m.topic.endswith('/guidance/diagnostics'):
                uid = int(m.topic.split('/')[1][4:])
                st = m.msg.header.stamp
                diags.setdefault(uid, {})[st.sec * 1_000_000_000 + st.nanosec] = dict(
                    zip(m.msg.name, m.msg.position))
    except BagError:
        raise
    except Exception as exc:  # noqa: B902 - any decoding failure means "not a bag of ours"
        raise BagError(f'{path}: not a readable rosbag2 MCAP bag ({exc.__class__.__name__}: '
                       f'{exc})') from None
    if not counts:
        raise BagError(f'{path}: no messages (not a bag, or empty)')
    missing = [t for t, ok in (('/planner/path', path_msg is not None),
                               ('/usv_<i>/odom', bool(odom))) if not ok]
    if missing:
        raise BagError(f'{path}: missing topic(s) {", ".join(missing)}: not a run of this '
                       'project, or recorded without the planner or the simulator')
    if status is None or status.get('state') != 'done':
        truncated = True
        status = dict(status or {})
        print(f'usv-analyze: warning: {path}: the run does not end in the bag (no "done" '
              'status): truncated recording, analyzed up to its last complete tick',
              file=sys.stderr)
    ids = sorted(odom)
    stamps = sorted(set.intersection(*(set(odom[i]) for i in ids)))
    if status.get('usv_ids') and sorted(status['usv_ids']) != ids:
        raise BagError(f'{path}: odometry of usv {sorted(set(status["usv_ids"]) - set(ids))} '
                       'missing')
    if not stamps:
        raise BagError(f"{path}: no tick with every USV's odometry")
    if not truncated and len(stamps) != int(status.get('ticks', len(stamps))):
        truncated = True
        print(f'usv-analyze: warning: {path}: {len(stamps)} complete ticks of '
              f'{status.get("ticks")}', file=sys.stderr)
    oids = sorted(obstacles)
    # Times count from tick 0 (the run's start_time, ns since the epoch; bags recorded before
    # start_time existed start at 0).
    start_ns = int(status.get('start_ns', stamps[0]))
    predictions = [((t - start_ns) * 1e-9, *rest) for t, *rest in predictions]
    if truth:  # navigation noise: the metrics are of the true states, as the batch's are
        if sorted(truth) != ids:
            raise BagError(f'{path}: ground truth of only usv {sorted(truth)}')
        stamps = [s for s in stamps if all(s in truth[i] for i in ids)]
        odom = truth
    arrays = {
        'times_s': np.array([(s - start_ns) * 1e-9 for s in stamps]),
        'positions': np.array([[odom[i][s][:2] for i in ids] for s in stamps]),
        'yaws': np.array([[odom[i][s][2] for i in ids] for s in stamps]),
        'speeds': np.array([[odom[i][s][3] for i in ids] for s in stamps]),
        'obstacles': np.array([[obstacles[k].get(s, (math.nan, math.nan)) for k in oids]
                               for s in stamps]).reshape(len(stamps), len(oids), 2),
    }
    nan = float('nan')
    if not truncated:
        # The run's last tick is observed, not stepped: the batch runner's trace has no
        # guidance outputs there, and the nodes' answers to it are never applied. Counted
        # alike (the guard's ticks of a bag and of its batch run agree).
        for i in diags:
            diags[i].pop(stamps[-1], None)
    for key in ('w_s', 'cross_track_m', 'cmd_speed', 'cmd_yaw_rate', 'guard'):
        arrays[key] = np.array([[diags.get(i, {}).get(s, {}).get(key, nan) for i in ids]
                                for s in stamps])
    for key in ('inter', 'moving'):
        arrays[f'force_{key}'] = np.array([[math.hypot(
            diags.get(i, {}).get(s, {}).get(f'force_{key}_x', nan),
            diags.get(i, {}).get(s, {}).get(f'force_{key}_y', nan)) for i in ids]
            for s in stamps])
    path_pts = np.array([[p.pose.position.x, p.pose.position.y] for p in path_msg.poses])
    return Run(path, status, path_pts, ids, arrays, truncated, counts, predictions)


def main(argv: Optional[List[str]] = None) -> int:
    """Run ``usv-analyze``; returns 0, or 2 on a bag it cannot analyze."""
    p = argparse.ArgumentParser(prog='usv-analyze', description=__doc__.split('\n\n')[0])
    p.add_argument('bags', nargs='+', metavar='BAG')
    p.add_argument('--json', action='store_true', help='print the rows as JSON')
    p.add_argument('--plots', metavar='DIR', help='write the paper-style figures here')
    p.add_argument('--csv', metavar='FILE', help='write the rows as CSV')
    args = p.parse_args(argv)
    try:
        runs = [load_run(b) for b in args.bags]
    except BagError as exc:
        print(f'usv-analyze: error: {exc}', file=sys.stderr)
        return 2
    rows = [r.row() for r in runs]
    fields = list(KEY_FIELDS) + list(ROW_FIELDS)
    if args.csv:
        with open(args.csv, 'w', newline='', encoding='utf-8') as f:
            w = csv.DictWriter(f, fieldnames=fields)
            w.writeheader()
            for r in rows:
                w.writerow({k: r[k] for k in fields})
    if args.plots:
        for file in write_plots(args.plots, runs):
            print(f'usv-analyze: figure {file}', file=sys.stderr)
    if args.json:
        print(json.dumps([{k: json_value(r[k]) for k in fields} for r in rows]))
    else:
        for run, r in zip(runs, rows):
            print(f'{run.bag}: {run.scenario} / {run.method}' +
                  (' (truncated)' if run.truncated else ''))
            for k in ROW_FIELDS:
                v = r[k]
                print(f'  {k:26s} {v:.3f}' if isinstance(v, float) else f'  {k:26s} {v}')
    return 0


def write_plots(out_dir: str, runs: List[Run]) -> List[str]:
    """Write the figures; runs of one scenario share axes (one folder per scenario)."""
    from usv_planner.map_io import load_map
    from usv_sim.record.figures import write_figures
    from usv_sim.sim.scenario import load_scenario, ScenarioError

    files = []
    for scenario in dict.fromkeys(r.scenario for r in runs):
        group = [r for r in runs if r.scenario == scenario]
        harbor = None
        try:
            harbor = load_map(load_scenario(scenario).map_yaml)
        except (ScenarioError, ValueError):
            pass  # a scenario not shipped here: figures without the map underlay
        by_method, predictions = {}, {}
        for r in group:
            key = r.method if r.method not in by_method else f'{r.method} ({r.bag})'
            by_method[key] = r.arrays
            predictions[key] = r.predictions
        written = write_figures(os.path.join(out_dir, scenario), scenario, by_method,
                                group[0].usv_ids, harbor, group[0].path, predictions)
        files += list(written.values())
    return files


if __name__ == '__main__':
    sys.exit(main())
