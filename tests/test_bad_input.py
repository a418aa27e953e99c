"""Bad input gets one clear line (file and field), exit 2, no traceback, no partial bag."""

import os
import subprocess

import numpy as np
from PIL import Image
import pytest
import yaml

from conftest import ROOT, short_scenario

GOOD_MAP = ('image: m.png\nresolution: 3.6\norigin: [0.0, 0.0, 0.0]\nnegate: 0\n'
            'occupied_thresh: 0.65\nfree_thresh: 0.196\n')


def one_line_exit_2(cmd, env=None, timeout=180):
    proc = subprocess.run(cmd, capture_output=True, text=True, timeout=timeout, env=env,
                          cwd=ROOT)
    assert proc.returncode == 2, (cmd, proc.returncode, proc.stderr[-2000:])
    lines = [ln for ln in proc.stderr.strip().splitlines()
             if not ln.startswith(('demo:', '[setup]'))]
    assert len(lines) == 1, proc.stderr
    assert 'Traceback' not in proc.stderr
    return lines[0]


def make_map(tmp_path, text=GOOD_MAP, pixels=None, image=True):
    if image:
        arr = np.full((50, 50), 254, np.uint8) if pixels is None else pixels
        Image.fromarray(arr).save(tmp_path / 'm.png')
    (tmp_path / 'm.yaml').write_text(text)
    return str(tmp_path / 'm.yaml')


@pytest.mark.parametrize('case, field', [
    ('missing yaml', None), ('missing image', 'image'), ('unreadable image', 'image'),
    ('wrong type', 'resolution'), ('threshold out of range', 'occupied_thresh'),
    ('no water', 'image')])
def test_bad_maps(tmp_path, case, field):
    if case == 'missing yaml':
        path = str(tmp_path / 'absent.yaml')
    elif case == 'missing image':
        path = make_map(tmp_path, image=False)
    elif case == 'unreadable image':
        path = make_map(tmp_path)
        (tmp_path / 'm.png').write_bytes(b'\x89PNG broken')
    elif case == 'wrong type':
        path = make_map(tmp_path, GOOD_MAP.replace('3.6', '"big"'))
    elif case == 'threshold out of range':
        path = make_map(tmp_path, GOOD_MAP.replace('0.65', '7'))
    else:
        path = make_map(tmp_path, pixels=np.zeros((50, 50), np.uint8))
    line = one_line_exit_2(['usv-plan', '--map', path, '--start', '10,10', '--goal', '20,20'])
    assert path in line
    if field:
        assert f"'{field}'" in line


def scenario_with(tmp_path, change):
    path = short_scenario(tmp_path)
    doc = yaml.safe_load(open(path))
    change(doc)
    open(path, 'w').write(yaml.safe_dump(doc))
    return path


CASES = [
    ('unknown key', lambda d: d.update(speed=3), 'speed'),
    ('wrong type', lambda d: d['team'].update(n='three'), 'team.n'),
    ('t_r <= 0', lambda d: d['team'].update(t_r_s=-6.0), 'team.t_r_s'),
    ('v_max <= 0', lambda d: d['team'].update(v_max_mps=0.0), 'team.v_max_mps'),
    ('d_repel >= d', lambda d: d.update(guidance={'repel_ratio': 1.0}), 'guidance.repel_ratio'),
    ('n < 1', lambda d: d['team'].update(n=0), 'team.n'),
    ('leader not in team', lambda d: d['team'].update(leader=4), 'team.leader'),
    ('start on land', lambda d: d.update(start=[200.0, 6000.0]), 'start'),
    ('follower on land', lambda d: d['team'].update(
        usvs=[{'id': 2, 'offset_m': [0.0, -300.0]}]), 'team'),
]


@pytest.mark.parametrize('name, change, key', CASES, ids=[c[0] for c in CASES])
def test_bad_scenarios_in_batch_and_demo(tmp_path, ros_env, name, change, key):
    path = scenario_with(tmp_path, change)
    line = one_line_exit_2(['usv-batch', '--scenario', path, '--out', str(tmp_path / 'o')])
    assert path in line and f"'{key}'" in line, line
    bag = tmp_path / 'bag'
    line = one_line_exit_2(['bash', os.path.join(ROOT, 'scripts', 'demo.sh'), path, 'eaw'],
                           env=dict(ros_env, USV_BAG=str(bag),
                                    USV_LOG_DIR=str(tmp_path / 'logs')))
    assert f"'{key}'" in line
    assert not bag.exists()  # refused before any node started: no partial bag
