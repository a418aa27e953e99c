"""A batch folder's journal: the manifest of its arguments and its rows as they complete."""

import hashlib
import json
import os
from typing import Any, Dict, List, Optional, Tuple

MANIFEST = 'batch.json'
ROWS = 'rows.jsonl'
VERSION = 1

Key = Tuple[str, str, int]
"""A row's identity in its batch: (scenario name, method, trial)."""


class JournalError(ValueError):
    """A batch folder that cannot be resumed; the message names the file and what is wrong."""


def file_digest(path: str) -> str:
    """Return the SHA-256 of a file's bytes."""
    with open(path, 'rb') as f:
        return hashlib.sha256(f.read()).hexdigest()


def row_key(row: Dict[str, object]) -> Key:
    """Return the identity of a row."""
    return (str(row['scenario']), str(row['method']), int(row['trial']))


class Journal:
    """
    The journal of a batch folder DIR: a manifest and rows.

    ``DIR/batch.json`` holds the batch's arguments and the digests of its input files,
    ``DIR/rows.jsonl`` one row per line, appended and flushed to disk as each run completes.

    Floats are written with ``repr`` precision (non-finite ones as ``Infinity``/``NaN``), so a
    row read back is bit-identical to the row written. A line cut short by a kill is dropped
    on reading (that run is simply done again).
    """

    def __init__(self, out_dir: str) -> None:
        """Use the batch folder ``out_dir``."""
        self.dir = out_dir
        self._f = None

    @property
    def manifest_path(self) -> str:
        """Return the manifest's path."""
        return os.path.join(self.dir, MANIFEST)

    @property
    def rows_path(self) -> str:
        """Return the rows' path."""
        return os.path.join(self.dir, ROWS)

    def start(self, manifest: Dict[str, Any]) -> None:
        """Begin a new batch: write its manifest, empty the rows."""
        os.makedirs(self.dir, exist_ok=True)
        tmp = self.manifest_path + '.part'
        with open(tmp, 'w', encoding='utf-8') as f:
            json.dump(dict(manifest, version=VERSION), f, indent=1)
        os.replace(tmp, self.manifest_path)
        self._f = open(self.rows_path, 'w', encoding='utf-8')

    def read_manifest(self) -> Dict[str, Any]:
        """
        Return the manifest of a batch to resume.

        :raises JournalError: no manifest, an unreadable one, or one of another version.
        """
        try:
            with open(self.manifest_path, 'r', encoding='utf-8') as f:
                doc = json.load(f)
        except FileNotFoundError:
            raise JournalError(f'{self.manifest_path}: no such file (not a usv-batch folder, '
                               'or one written before batches were journalled)') from None
        except (OSError, ValueError) as exc:
            raise JournalError(f'{self.manifest_path}: not readable ({exc})') from None
        if not isinstance(doc, dict) or doc.get('version') != VERSION:
            raise JournalError(f'{self.manifest_path}: not a batch manifest of version '
                               f'{VERSION}')
        return doc

    def _read(self) -> Tuple[Dict[Key, Dict[str, object]], int]:
        """Return the complete rows written so far and the bytes they take."""
        done: Dict[Key, Dict[str, object]] = {}
        good = 0
        try:
            with open(self.rows_path, 'rb') as f:
                data = f.read()
        except FileNotFoundError:
            data = b''
        for line in data.splitlines(keepends=True):
            if not line.endswith(b'\n'):
                break
            try:
                row = json.loads(line)
                done[row_key(row)] = row
            except (ValueError, KeyError, TypeError):
                break
            good += len(line)
        return done, good

    def resume(self) -> Dict[Key, Dict[str, object]]:
        """Return the rows already written (by key) and reopen the rows for appending."""
        done, good = self._read()
        with open(self.rows_path, 'ab') as f:
            f.truncate(good)  # a line cut short by the kill
        self._f = open(self.rows_path, 'a', encoding='utf-8')
        return done

    def append(self, row: Dict[str, object]) -> None:
        """Append one row and flush it to disk."""
        self._f.write(json.dumps(row) + '\n')
        self._f.flush()
        os.fsync(self._f.fileno())

    def close(self) -> None:
        """Close the rows file."""
        if self._f is not None:
            self._f.close()
            self._f = None


def read_rows(out_dir: str) -> List[Dict[str, object]]:
    """Return every complete row of a batch folder's journal, leaving it as it is."""
    return list(Journal(out_dir)._read()[0].values())


def optional_digest(path: Optional[str]) -> Optional[str]:
    """Return the digest of ``path``, or None when there is no file."""
    return None if path is None else file_digest(path)
