"""
The bag decodes with Foxglove's own libraries (@mcap/core, @foxglove/rosmsg,
@foxglove/rosmsg2-serialization), the code Foxglove itself opens files with.

Needs Node.js and npm: ``scripts/test.sh`` installs the pinned packages of
tests/foxglove/package.json into tests/foxglove/node_modules as part of its set-up. Outside CI a
missing Node.js or a failed install skips, saying why; in CI (``CI`` set) it fails.
"""

import json
import os
import shutil
import subprocess

import pytest

from conftest import bag_mcap, ROOT

# pytest-xdist: this module runs on one worker (tests/conftest.py ONE_WORKER), and its fixtures
# are of session scope: made once for the module's tests.

HERE = os.path.join(ROOT, 'tests', 'foxglove')


def _unavailable(reason):
    if os.environ.get('CI'):
        pytest.fail(f'{reason} (in CI the Foxglove decode must run)')
    pytest.skip(reason)


@pytest.fixture(scope='session')
def decoder():
    if shutil.which('node') is None or shutil.which('npm') is None:
        _unavailable('Node.js and npm are not installed')
    if not os.path.isdir(os.path.join(HERE, 'node_modules', '@foxglove', 'rosmsg')):
        proc = subprocess.run(['npm', 'ci', '--no-audit', '--no-fund', '--silent'],
                              cwd=HERE, capture_output=True, text=True, timeout=600)
        if proc.returncode != 0:
            _unavailable(f'npm ci failed: {proc.stderr.strip()[-300:]}')
    return os.path.join(HERE, 'decode.js')


@pytest.fixture
def bag(bag_folder):
    """The .mcap of the sample bag and of a bag the current recorder has just written."""
    return bag_mcap(bag_folder)


def decode(decoder, mcap):
    proc = subprocess.run(['node', decoder, mcap], capture_output=True, text=True, timeout=300)
    assert proc.returncode == 0, proc.stderr[-2000:]
    return json.loads(proc.stdout)


def test_bag_decodes_with_foxglove_libraries(decoder, bag):
    from mcap.reader import make_reader

    result = decode(decoder, bag)
    assert result['profile'] == 'ros2' and result['footer'] and result['done']
    assert 'rosbag2' in result['metadata']
    with open(bag, 'rb') as f:
        summary = make_reader(f).get_summary()
    assert sum(result['counts'].values()) == summary.statistics.message_count
    visual = ('/map', '/planner/path', '/usv_1/pose', '/usv_1/markers', '/obstacles/markers',
              '/usv_1/detections')
    for topic in visual:
        assert result['frames'][topic] == ['map'], topic
