"""
The results of an exploration: a Parquet dataset, one partition per chunk.

``DIR/part-000012.parquet`` holds chunk 12.  A partition is written to a temporary file
in the same directory and renamed into place (atomic on POSIX), so a partition that
exists is complete, and an interrupted run leaves only whole partitions behind.  Each
file carries the run's description (model version, preset, fixed parameters, speed
range, design) in its schema metadata; ``DIR/_run.json`` holds the same and lets
``--resume`` refuse a directory made by a different run.  Readers (pandas, pyarrow,
Spark, DuckDB...) skip the ``_``- and ``.``-prefixed files.
"""

from __future__ import annotations

import json
import os
from pathlib import Path
import re
from typing import Any, Dict, List

__all__ = ['Dataset', 'DatasetError', 'read_dataset']

_PART = re.compile(r'^part-(\d{6})\.parquet$')
META_KEY = b'escooter_stability'


class DatasetError(RuntimeError):
    """The result directory cannot be used (written by another run, not writable)."""


def _part_name(chunk: int) -> str:
    return f'part-{chunk:06d}.parquet'


class Dataset:
    """A result directory for the run described by ``meta`` with ``chunks`` partitions."""

    def __init__(self, path, meta: Dict[str, Any], chunks: int, resume: bool):
        self.path = Path(path)
        self.meta = dict(meta, chunks=chunks)
        self.chunks = chunks
        run_file = self.path / '_run.json'
        try:
            self.path.mkdir(parents=True, exist_ok=True)
            if run_file.exists():
                stored = json.loads(run_file.read_text())
                if not resume:
                    raise DatasetError(f'{self.path} already holds results; rerun with '
                                       '--resume to complete them, or choose another --out')
                if stored != json.loads(json.dumps(self.meta)):
                    raise DatasetError(f'{self.path} holds the results of a different run '
                                       '(design, parameters, speeds or model version); '
                                       'choose another --out')
            elif any(_PART.match(p.name) for p in self.path.iterdir()):
                raise DatasetError(f'{self.path} holds partitions without _run.json')
            else:
                self._atomic_write(run_file, json.dumps(self.meta, indent=2).encode())
            for stale in self.path.glob('.part-*.tmp'):  # from an interrupted run
                stale.unlink()
        except OSError as exc:
            raise DatasetError(f'cannot use {self.path}: {exc.strerror or exc}') from None

    def done(self) -> List[int]:
        """Return the chunks whose partition exists."""
        found = (_PART.match(p.name) for p in self.path.iterdir())
        return sorted(int(m.group(1)) for m in found if m and int(m.group(1)) < self.chunks)

    def missing(self) -> List[int]:
        """Return the chunks still to compute."""
        done = set(self.done())
        return [c for c in range(self.chunks) if c not in done]

    def write(self, chunk: int, frame) -> Path:
        """Write the DataFrame of ``chunk`` atomically; return its path."""
        import pyarrow as pa
        import pyarrow.parquet as pq
        table = pa.Table.from_pandas(frame, preserve_index=False)
        table = table.replace_schema_metadata({
            **(table.schema.metadata or {}), META_KEY: json.dumps(self.meta).encode()})
        target = self.path / _part_name(chunk)
        tmp = self.path / f'.{target.name}.{os.getpid()}.tmp'
        try:
            with open(tmp, 'wb') as f:
                pq.write_table(table, f)
                f.flush()
                os.fsync(f.fileno())
            os.replace(tmp, target)
        except OSError as exc:
            raise DatasetError(f'cannot write {target}: {exc.strerror or exc}') from None
        return target

    @staticmethod
    def _atomic_write(path: Path, data: bytes) -> None:
        tmp = path.with_name(f'.{path.name}.{os.getpid()}.tmp')
        with open(tmp, 'wb') as f:
            f.write(data)
            f.flush()
            os.fsync(f.fileno())
        os.replace(tmp, path)


def read_dataset(path):
    """Return (DataFrame sorted by sample, run description) of a result directory."""
    import pandas as pd
    path = Path(path)
    meta = json.loads((path / '_run.json').read_text())
    parts = sorted(p for p in path.iterdir() if _PART.match(p.name))
    if not parts:
        return pd.DataFrame(), meta
    frame = pd.concat([pd.read_parquet(p) for p in parts], ignore_index=True)
    return frame.sort_values('sample', kind='stable').reset_index(drop=True), meta
