"""
A bag and the shipped layout as a user sees them in a real viewer (Lichtblick in Chromium).

``../shared/viewer/replay_check.sh`` opens the bag the current code records with "Open local
file(s)...", imports the layout with Layouts -> "Import from file...", seeks into the encounter
(105 s), then plays from 0 to 50 s, and saves screenshots. Asserted from its report: no panel
errors, no layout key the viewer rewrote, the plot titles shown; and from the 3D panel's
screenshots, after the seek and after playing, pixel counts by colour
(:mod:`usv_msgs_py.display`, the colours the publishers use): the map (water and land), the
path, every vessel and its trail, the obstacle, the FOV and repulsion circles and the EAW points
(at the seek: the obstacle enters a FOV at 92 s); each plot draws a line per vessel. The live
run: Lichtblick connected to the live bridge while the run goes on. Screenshots stay in
``log/viewer/``. The committed sample bag is held to the recorded bag's structure instead
(tests/test_bags.py).

Skipped, with the reason, without Chromium (``apt-get install -y chromium``; ``.ci/run`` does
it) or without the viewer (``$USV_VIEWER_DIR``, default ``../shared/viewer`` beside the repo).
"""

import json
import os
import shutil
import subprocess

import numpy as np
import pytest

from conftest import bag_mcap, ROOT

# Marked ``viewer``: scripts/test.sh runs these one at a time before the parallel run of the
# other system tests, the replay alone. The driver gives a screenshot 30 s (../shared/viewer,
# not ours to change), and software WebGL beside other work takes longer: two Chromiums at
# once failed both replays in a fresh-clone run, one beside the lockstep runs failed again at
# nice -10 (Chromium's renderer does not keep the niceness it is started with), and beside
# batches at nice 19 the seek's full-page shot timed out twice in one run. The live run
# tolerates a shot that times out; the pure-computation tests run beside it at nice 19.
pytestmark = pytest.mark.viewer

VIEWER = os.environ.get('USV_VIEWER_DIR', os.path.join(ROOT, '..', 'shared', 'viewer'))
CHROMIUM = os.environ.get('CHROMIUM', '/usr/bin/chromium')
LAYOUT = os.path.join(ROOT, 'src', 'usv_sim', 'usv_sim', 'foxglove', 'usv_layout.json')
SEEK_S = 105  # into the encounter of s1_n3 (the obstacle is inside every FOV)
PLAY_S = 50  # then played from 0 to here (vessels and trails drawn during playback)
LIVE_S = 30.0  # the live run [s of sim, at real time]; the clock is read every 500 ms
N_USVS = 3

# Colours of the layout's unlit layers (map, path) and what the publishers send.
WATER, LAND, PATH = (0xd6, 0xe6, 0xf2), (0x8a, 0x85, 0x70), (0x3c, 0x3c, 0x46)


def _rgb(color):
    return tuple(round(c * 255) for c in color[:3])


def exact(img, color, tol=12):
    """Pixels within ``tol`` (per channel) of an unlit colour (lines, the map)."""
    return int((np.abs(img - np.array(color)).max(axis=2) <= tol).sum())


def lit(img, color, lo=0.72, hi=1.5, tol=18):
    """
    Pixels of a lit mesh (arrows, discs) of ``color``: the colour scaled by a factor in [lo, hi].

    Lighting scales a mesh's colour; ``lo`` leaves out a trail drawn in the same colour x 0.6.
    """
    c = np.array(color, dtype=float)
    f = img @ c / (c @ c)
    resid = np.abs(img - f[..., None] * c).max(axis=2)
    return int(((f >= lo) & (f <= hi) & (resid <= tol)).sum())


def scene_counts(png):
    """Return {what: pixel count} of a 3D panel screenshot."""
    from PIL import Image
    from usv_msgs_py import display

    img = np.asarray(Image.open(png).convert('RGB')).astype(float)
    counts = {'water': exact(img, WATER), 'land': exact(img, LAND), 'path': exact(img, PATH),
              'obstacle': lit(img, _rgb(display.OBSTACLE_COLOR), lo=0.5),
              'eaw points': lit(img, _rgb(display.EAW_COLOR), lo=0.5),
              'fov circles': exact(img, _rgb(display.FOV_COLOR)),
              'repel circles': exact(img, _rgb(display.REPEL_COLOR))}
    for k in range(N_USVS):
        counts[f'usv_{k + 1}'] = lit(img, _rgb(display.usv_color(k)))
        counts[f'usv_{k + 1} trail'] = exact(img, _rgb(display.trail_color(k)))
    return counts


# The least a screenshot must show (pixels of a 794 x 878 panel at about 2 m per pixel): a
# vessel's 40 m arrow, a trail of more than 100 m, each circle, the map's water and land.
AT_LEAST = {'water': 20000, 'land': 20000, 'path': 300, 'obstacle': 15, 'eaw points': 30,
            'fov circles': 300, 'repel circles': 300,
            **{f'usv_{k + 1}': 15 for k in range(N_USVS)},
            **{f'usv_{k + 1} trail': 100 for k in range(N_USVS)}}


def need_viewer():
    """Skip, with the reason, when the viewer, Chromium or Node.js is missing."""
    if not os.path.isfile(os.path.join(VIEWER, 'replay_check.sh')):
        pytest.skip(f'no viewer at {VIEWER} (set USV_VIEWER_DIR)')
    if not os.access(CHROMIUM, os.X_OK):
        pytest.skip(f'no Chromium at {CHROMIUM} (apt-get install -y chromium)')
    if shutil.which('node') is None:
        pytest.skip('no Node.js (the viewer driver runs on it)')


SCREENSHOT_TIMEOUT = 'page.screenshot: Timeout 30000ms exceeded'
"""The viewer driver's own limit on one screenshot (../shared/viewer, not ours to change)."""
REPLAYS = 3
"""Replays made while each fails on SCREENSHOT_TIMEOUT alone (no other failure is retried)."""


def replay(bag, out):
    """
    Run replay_check.sh on a bag with the shipped layout; return its JSON report.

    The driver gives one screenshot 30 s. Measured here for the full-page shot in the
    encounter, on a machine with nothing else to do: 20 to 33 s (software WebGL), so a replay
    can fail on that limit alone, with no panel error and nothing wrong with the bag or the
    layout. Such a replay, and only such, is made again, up to :data:`REPLAYS` in all (two of
    six viewer runs on 2026-12-17 needed a second: the seek's full-page shot, alone on the
    machine); a timeout in every one fails the test, and every retry is recorded in
    ``log/viewer_retries.jsonl``.
    """
    from conftest import record_measurement

    need_viewer()
    script = os.path.join(VIEWER, 'replay_check.sh')
    for attempt in range(1, REPLAYS + 1):
        shutil.rmtree(out, ignore_errors=True)
        proc = subprocess.run(['bash', script, bag_mcap(bag), LAYOUT, out, str(SEEK_S),
                               str(PLAY_S)], capture_output=True, text=True, timeout=600)
        assert proc.returncode == 0, (proc.stderr[-2000:], open(
            os.path.join(out, 'driver.log')).read()[-3000:] if os.path.isfile(
            os.path.join(out, 'driver.log')) else '')
        report = json.loads(proc.stdout.strip().splitlines()[-1])
        failure = report.get('failure') or {}
        if attempt == REPLAYS or not failure.get('error', '').startswith(SCREENSHOT_TIMEOUT):
            return report
        record_measurement('viewer_retries', {'bag': report.get('bag'), 'failure': failure})


@pytest.fixture(scope='session')
def layout():
    with open(LAYOUT, encoding='utf-8') as f:
        return json.load(f)


def test_the_viewer_shows_the_run(fresh_demo, layout):
    """
    The bag the current code records, replayed with the shipped layout.

    The committed sample is not replayed too (two more minutes of software WebGL): it has this
    bag's topics, schemas, QoS and rates (tests/test_bags.py), which is what the viewer reads.
    """
    proc, bag_folder, _, _ = fresh_demo
    assert proc.returncode == 0, proc.stderr[-2000:]
    name = os.path.basename(os.path.normpath(bag_folder))
    out = os.path.join(ROOT, 'log', 'viewer', 'fresh')
    report = replay(bag_folder, out)
    assert report['bag'] == name + '.mcap'
    assert not report.get('failure'), report['failure']
    assert report['panelErrors'] == []
    assert report['layoutChangedByViewer'] == []  # nothing rewritten on import
    assert report['pageErrors'] == [] and report['consoleErrors'] == []
    titles = [layout['configById'][p]['lichtblickPanelTitle'] for p in report['panels']]
    assert report['panelTitles'] == titles
    assert report['play']['reached'] >= PLAY_S - 1.0
    # The driver names the played shots by the second it reached (50 or 51).
    played = f"06_played{round(report['play']['reached'])}"
    # Everything at the seek into the encounter; after playing to PLAY_S everything but the EAW
    # points (the obstacle enters a FOV at 92 s; playing there costs 35 s more of software
    # WebGL per replay, and the seek shot shows them).
    for shot, need in ((f'03_seek{SEEK_S}_3D_usvscene.png', AT_LEAST),
                       (f'{played}_3D_usvscene.png',
                        {k: v for k, v in AT_LEAST.items() if k != 'eaw points'})):
        counts = scene_counts(os.path.join(out, shot))
        short = {k: (counts[k], n) for k, n in need.items() if counts[k] < n}
        assert not short, f'{shot}: too few pixels (seen, needed): {short}; all: {counts}'
    # Every plot draws one line per vessel in its colour: seen in at least 15 pixel columns of
    # the panel's lower 55 % (the floating legend, with a swatch of each colour, is above it).
    from PIL import Image
    from usv_msgs_py import display
    for panel in ('Plot_ws', 'Plot_xte', 'Plot_dm'):
        img = np.asarray(Image.open(os.path.join(out, f'{played}_{panel}.png'))
                         .convert('RGB')).astype(float)
        low = img[int(0.45 * img.shape[0]):]
        for k in range(N_USVS):
            line = np.abs(low - np.array(_rgb(display.usv_color(k)))).max(axis=2) <= 40
            assert line.any(axis=0).sum() >= 15, (panel, f'usv_{k + 1}')


def driver_dir():
    """Return the viewer driver's folder (playwright-core installed, as replay_check.sh does)."""
    cache = os.environ.get('USV_VIEWER_CACHE', '/tmp/usv-viewer-driver')
    if not os.path.isfile(os.path.join(cache, 'node_modules', 'playwright-core', 'package.json')):
        os.makedirs(cache, exist_ok=True)
        for f in ('package.json', 'package-lock.json'):
            shutil.copy(os.path.join(VIEWER, 'driver', f), cache)
        subprocess.run(['npm', 'ci', '--silent', '--no-audit', '--no-fund'], cwd=cache,
                       check=True, capture_output=True, timeout=600)
    shutil.copy(os.path.join(VIEWER, 'driver', 'common.mjs'), cache)
    shutil.copy(os.path.join(ROOT, 'tests', 'viewer', 'live.mjs'), cache)
    return cache


def test_the_viewer_shows_a_live_run(ros_env, tmp_path, layout):
    """Lichtblick connected to ``USV_LIVE=1 scripts/demo.sh`` draws the run with the layout."""
    from conftest import free_port, short_scenario, start_live_demo

    need_viewer()
    cache = driver_dir()
    out = os.path.join(ROOT, 'log', 'viewer', 'live')
    shutil.rmtree(out, ignore_errors=True)
    data = tmp_path / 'data'
    data.mkdir()
    os.symlink(LAYOUT, data / 'usv_layout.json')
    http_port, ws_port = free_port(), free_port()
    server = subprocess.Popen(['python3', os.path.join(VIEWER, 'serve.py'), str(http_port),
                               os.path.join(VIEWER, 'lichtblick'), str(data)],
                              stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    # The viewer loads (11 s here alone: software WebGL) and retries the connection while the
    # nodes start (10-20 s before tick 0), so the two start together (waiting for the viewer's
    # ready first cost those seconds). A viewer that came up late would miss the run's start:
    # the clocks and the last shot below say whether it saw enough. Paced at 1 (real time):
    # LIVE_S of sim, the viewer's shots (every 2 s once sim time moves) within it.
    viewer = subprocess.Popen(
        ['node', os.path.join(cache, 'live.mjs'), '--app', f'http://127.0.0.1:{http_port}/',
         '--ws', f'ws://127.0.0.1:{ws_port}', '--layout-url', '/data/usv_layout.json',
         '--layout-name', 'usv_layout.json', '--out', out, '--shots', '4',
         '--every-ms', '2000', '--chromium', CHROMIUM],
        stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    proc = None
    try:
        scenario = short_scenario(tmp_path, duration_s=LIVE_S)
        proc, bag, logs = start_live_demo(ros_env, tmp_path, scenario, 1.0, ws_port)
        stdout, stderr = viewer.communicate(timeout=400)
        assert viewer.returncode == 0, stderr[-2000:]
        report = json.loads(stdout.strip().splitlines()[-1])
        _, err = proc.communicate(timeout=300)
        assert proc.returncode == 0, err[-2000:]
    finally:
        server.kill()
        for p in (viewer, proc):
            if p is not None and p.poll() is None:
                p.kill()
    assert not report.get('failure'), report['failure']
    assert report['pageErrors'] == []
    assert [p['title'] for p in report['panels']] == [
        layout['configById'][p['id']]['lichtblickPanelTitle'] for p in report['panels']]
    # Watched while it ran: the viewer's clock (sim time, a 2025 date), read at each shot and
    # every 500 ms between, shows two different times before the run's end (LIVE_S after
    # 12:00:00). On 2 cores with software
    # WebGL a screenshot during the run may time out (the viewer falls behind as its plots
    # fill); the clock is read all the same, and the scene is checked on the last screenshot
    # that came out, during the run or after it (what the viewer drew from the live data).
    clocks = [s['clock'] for s in report['shots']] + report['clocks']
    assert all(c and c.startswith('2025-01-01') for c in clocks), report['shots']
    end = f'2025-01-01 12:{int(LIVE_S) // 60:02d}:{int(LIVE_S) % 60:02d}'
    assert len({c for c in clocks if not c.startswith(end)}) >= 2, clocks
    shots = [s for s in report['shots'] if s.get('scene')]
    assert shots, report['shots']
    # At least 10 s into the run each vessel's trail is over 30 m long (15 px at 2 m/px, 2 px
    # wide), not yet the 100 m a replay at 105 s has; the obstacle may not be in view yet, so
    # neither it nor the EAW points are asked for.
    assert shots[-1]['clock'] >= '2025-01-01 12:00:10', report['shots']
    counts = scene_counts(shots[-1]['scene'])
    need = {k: (30 if k.endswith('trail') else v) for k, v in AT_LEAST.items()
            if k not in ('obstacle', 'eaw points')}
    short = {k: (counts[k], n) for k, n in need.items() if counts[k] < n}
    assert not short, f'live: too few pixels (seen, needed): {short}; all: {counts}'
