"""Resumable sweep results: a Parquet dataset folder written one finished chunk at a time.

Layout of the folder (readable as one table by ``pyarrow.parquet.read_table(folder)``,
``pyarrow.dataset`` or pandas, which skip names starting with "." and "_"):

- ``_sweep.json``: the spec hash, the canonical spec, design/chunk counts and the column
  schema, written once when the sweep starts;
- ``part-<chunk>.parquet``: the rows of one chunk (design_id, parameters, outputs), with the
  spec hash in the file's key-value metadata. Each is written to a hidden temporary name,
  flushed to disk and renamed into place, so a part-file is either complete or absent;
- ``_sweep.lock``: held (``flock``) while a sweep writes, so two runs cannot share a folder.

A run that is interrupted leaves only complete part-files (and perhaps a hidden temporary
one, removed by the next run); the next run with the same spec skips the chunks already there.
A different spec (different hash) is refused rather than mixed in.
"""

from __future__ import annotations

import fcntl
import json
import os
import re
import uuid
from pathlib import Path

import pyarrow as pa
import pyarrow.parquet as pq

from ..errors import InputError
from .spec import SweepSpec

MANIFEST = "_sweep.json"
LOCK = "_sweep.lock"
HASH_KEY = b"regen_suspension.spec_hash"
CHUNK_KEY = b"regen_suspension.chunk"
_PART = re.compile(r"^part-(\d+)\.parquet$")
_TEMP_PREFIX = ".part-"


class ResultStoreError(InputError):
    """A results folder that cannot be used for this sweep (other spec, damaged, busy)."""


def part_name(chunk: int) -> str:
    return f"part-{chunk:06d}.parquet"


def _write_atomic(path: Path, write) -> None:
    """Write through ``write(tmp_path)`` to a hidden temporary file, fsync, rename into place."""
    tmp = path.with_name(f"{_TEMP_PREFIX}{path.name}.{uuid.uuid4().hex}.tmp")
    try:
        write(tmp)
        with open(tmp, "rb") as f:
            os.fsync(f.fileno())
        os.replace(tmp, path)
    finally:
        tmp.unlink(missing_ok=True)
    # Make the rename itself durable.
    fd = os.open(path.parent, os.O_RDONLY)
    try:
        os.fsync(fd)
    finally:
        os.close(fd)


class ResultStore:
    """The results folder of one sweep; use as a context manager (holds the folder's lock)."""

    def __init__(self, folder: str | os.PathLike, spec: SweepSpec, schema: pa.Schema):
        self.folder = Path(folder)
        self.spec = spec
        self.schema = schema.with_metadata({HASH_KEY: spec.hash.encode()})
        self._lock_fd: int | None = None

    def __enter__(self) -> ResultStore:
        if self.folder.exists() and not self.folder.is_dir():
            raise ResultStoreError(f"{self.folder}: exists and is not a results folder")
        self.folder.mkdir(parents=True, exist_ok=True)
        fd = os.open(self.folder / LOCK, os.O_RDWR | os.O_CREAT, 0o644)
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            os.close(fd)
            raise ResultStoreError(
                f"{self.folder}: another sweep is writing to this folder right now"
            ) from None
        self._lock_fd = fd
        try:
            self._check_manifest()
            for stale in self.folder.glob(f"{_TEMP_PREFIX}*.tmp"):
                stale.unlink()  # a chunk that was being written when a run died
        except BaseException:
            self.__exit__(None, None, None)
            raise
        return self

    def __exit__(self, *exc) -> None:
        if self._lock_fd is not None:
            fcntl.flock(self._lock_fd, fcntl.LOCK_UN)
            os.close(self._lock_fd)
            self._lock_fd = None

    def _manifest(self) -> dict:
        spec = self.spec
        return {
            "spec_hash": spec.hash,
            "spec_source": spec.source,
            "n_designs": spec.n_designs,
            "chunk_size": spec.chunk_size,
            "n_chunks": spec.n_chunks,
            "columns": [{"name": f.name, "type": str(f.type)} for f in self.schema],
            "spec": spec.canonical(),
        }

    def _check_manifest(self) -> None:
        path = self.folder / MANIFEST
        if not path.exists():
            if any(self.folder.glob("part-*.parquet")):
                raise ResultStoreError(f"{self.folder}: has part-files but no {MANIFEST}")
            text = json.dumps(self._manifest(), indent=2) + "\n"
            _write_atomic(path, lambda tmp: tmp.write_text(text, encoding="utf-8"))
            return
        try:
            stored = json.loads(path.read_text(encoding="utf-8"))["spec_hash"]
        except (ValueError, KeyError) as err:
            raise ResultStoreError(f"{path}: unreadable manifest ({err})") from None
        if stored != self.spec.hash:
            raise ResultStoreError(
                f"{self.folder} holds results of a different sweep (spec hash {stored[:12]}..., "
                f"this spec {self.spec.hash[:12]}...): the spec, its base vehicle or the "
                "program version changed since they were written. Use another --out folder, "
                "or delete the folder to start over"
            )

    def finished_chunks(self) -> set[int]:
        """Chunks whose part-file is in place (each checked against the spec hash)."""
        done = set()
        for path in self.folder.iterdir():
            match = _PART.match(path.name)
            if not match:
                continue
            chunk = int(match.group(1))
            meta = pq.read_schema(path).metadata or {}
            if meta.get(HASH_KEY) != self.spec.hash.encode() or not (
                0 <= chunk < self.spec.n_chunks
            ):
                raise ResultStoreError(f"{path}: does not belong to this sweep")
            done.add(chunk)
        return done

    def write_chunk(self, chunk: int, columns: dict) -> None:
        """Write one chunk's rows (column name -> array, in schema order) atomically."""
        table = pa.Table.from_pydict(
            {f.name: columns[f.name] for f in self.schema}, schema=self.schema
        )
        expected = len(self.spec.chunk_range(chunk))
        if table.num_rows != expected:
            raise ValueError(f"chunk {chunk} has {table.num_rows} rows, expected {expected}")
        table = table.replace_schema_metadata(
            {**table.schema.metadata, CHUNK_KEY: str(chunk).encode()}
        )
        path = self.folder / part_name(chunk)
        _write_atomic(path, lambda tmp: pq.write_table(table, tmp))


def read_results(folder: str | os.PathLike) -> pa.Table:
    """All finished rows of a results folder, sorted by design_id."""
    folder = Path(folder)
    if not (folder / MANIFEST).exists():
        raise ResultStoreError(f"{folder}: not a sweep results folder (no {MANIFEST})")
    parts = sorted(p for p in folder.iterdir() if _PART.match(p.name))
    if not parts:
        raise ResultStoreError(f"{folder}: no finished chunks yet")
    table = pa.concat_tables(pq.read_table(p) for p in parts)
    return table.sort_by("design_id")
