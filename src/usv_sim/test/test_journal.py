"""The batch journal: manifest, rows bit for bit, a torn or bad line, resume, errors by file."""

import hashlib
import json
import math
import os

import pytest
from usv_sim.lab.cluster import journal
from usv_sim.lab.cluster.journal import (file_digest, Journal, JournalError, optional_digest,
                                         read_rows, row_key)


def rows(n):
    return [{'scenario': 's1_n3', 'method': 'eaw', 'trial': k, 'x': 0.1 * k + 1e-17,
             'bad': math.inf if k % 2 else math.nan} for k in range(n)]


def test_start_writes_the_manifest_with_its_version_and_empties_the_rows(tmp_path):
    out = tmp_path / 'batch'
    j = Journal(str(out))
    assert j.manifest_path == str(out / 'batch.json')
    assert j.rows_path == str(out / 'rows.jsonl')
    (tmp_path / 'batch').mkdir()
    (out / 'rows.jsonl').write_text('{"old": 1}\n')
    j.start({'scenarios': ['s1_n3'], 'version': 0})
    j.close()
    doc = json.loads((out / 'batch.json').read_text())
    assert doc == {'scenarios': ['s1_n3'], 'version': journal.VERSION}
    assert (out / 'batch.json').read_text().startswith('{\n "')  # indent 1
    assert (out / 'rows.jsonl').read_text() == ''
    assert sorted(os.listdir(out)) == ['batch.json', 'rows.jsonl']  # no .part left
    assert Journal(str(out)).read_manifest() == doc


def test_rows_read_back_bit_for_bit_one_line_each_on_disk_at_once(tmp_path):
    j = Journal(str(tmp_path))
    j.start({})
    for r in rows(4):
        j.append(r)
        # flushed at once: another reader sees it before close
        assert read_rows(str(tmp_path))[-1]['trial'] == r['trial']
    j.close()
    j.close()  # twice is fine
    text = (tmp_path / 'rows.jsonl').read_text()
    assert text.count('\n') == 4 and text.endswith('\n')
    back = read_rows(str(tmp_path))
    assert [r['x'] for r in back] == [r['x'] for r in rows(4)]
    assert math.isnan(back[0]['bad']) and back[1]['bad'] == math.inf


def test_a_torn_or_bad_line_ends_what_is_read_and_resume_cuts_it_off(tmp_path):
    j = Journal(str(tmp_path))
    j.start({})
    for r in rows(3):
        j.append(r)
    j.close()
    path = tmp_path / 'rows.jsonl'
    good = path.read_bytes()
    for tail in (b'{"scenario": "s1_n3", "meth', b'not json\n', b'{"scenario": "s"}\n',
                 b'[1, 2]\n'):
        path.write_bytes(good + tail + json.dumps(rows(4)[3]).encode() + b'\n')
        assert [r['trial'] for r in read_rows(str(tmp_path))] == [0, 1, 2]
    path.write_bytes(good + b'{"scenario": "s1_n3", "meth')
    j = Journal(str(tmp_path))
    done = j.resume()
    assert sorted(done) == [('s1_n3', 'eaw', 0), ('s1_n3', 'eaw', 1), ('s1_n3', 'eaw', 2)]
    assert path.read_bytes() == good  # the torn line is gone
    j.append(rows(4)[3])
    j.close()
    assert [r['trial'] for r in read_rows(str(tmp_path))] == [0, 1, 2, 3]


def test_resume_of_a_folder_without_rows_starts_empty(tmp_path):
    j = Journal(str(tmp_path))
    assert j.resume() == {}
    j.append(rows(1)[0])
    j.close()
    assert len(read_rows(str(tmp_path))) == 1


def test_a_later_row_of_the_same_key_replaces_the_earlier(tmp_path):
    j = Journal(str(tmp_path))
    j.start({})
    j.append(dict(rows(1)[0], x=1.0))
    j.append(dict(rows(1)[0], x=2.0))
    j.close()
    assert [r['x'] for r in read_rows(str(tmp_path))] == [2.0]


def test_close_closes_the_rows_file_once(tmp_path):
    j = Journal(str(tmp_path / 'batch'))
    j.close()  # nothing open: nothing to do
    j.start({'a': 1})
    f = j._f
    j.append(rows(1)[0])
    j.close()
    assert f.closed
    j.close()  # again: still nothing to do


NO_MANIFEST = ('no such file (not a usv-batch folder, or one written before batches were '
               'journalled)')


@pytest.mark.parametrize('text, what', [(None, NO_MANIFEST), ('{not json', 'not readable'),
                                        ('[1]', 'version 1'), ('{"version": 2}', 'version 1'),
                                        ('{"a": 1}', 'version 1')])
def test_read_manifest_refuses_what_is_not_a_manifest_naming_the_file(tmp_path, text, what):
    if text is not None:
        (tmp_path / 'batch.json').write_text(text)
    with pytest.raises(JournalError) as exc:
        Journal(str(tmp_path)).read_manifest()
    assert str(tmp_path / 'batch.json') in str(exc.value) and what in str(exc.value)


def test_keys_and_digests():
    assert row_key({'scenario': 's', 'method': 'aw', 'trial': '3'}) == ('s', 'aw', 3)
    assert row_key({'scenario': 1, 'method': 2, 'trial': 3.0}) == ('1', '2', 3)
    assert optional_digest(None) is None


def test_file_digest_is_the_sha256_of_the_bytes(tmp_path):
    f = tmp_path / 'f'
    f.write_bytes(b'abc\x00')
    assert file_digest(str(f)) == hashlib.sha256(b'abc\x00').hexdigest()
    assert optional_digest(str(f)) == file_digest(str(f))
