"""Resumable sweep results: a Parquet dataset folder written one finished chunk at a time.

Layout of the folder (readable as one table by ``pyarrow.parquet.read_table(folder)``,
``pyarrow.dataset`` or pandas, which skip names starting with "." and "_"):

- ``_sweep.json``: the spec hash, the canonical spec, design/chunk counts and the column
  schema, written once when the sweep starts;
- ``part-<chunk>.parquet``: the rows of one chunk (design_id, parameters, outputs). Its
  key-value metadata records the spec hash, the chunk number, the chunk's design-id range and
  the SHA-256 of its data (:func:`data_checksum`). Each is written to a hidden temporary name,
  read back and checked, flushed to disk and renamed into place, so a part-file is either
  complete or absent;
- ``_sweep.lock``: held (``flock``) while a sweep writes, so two runs cannot share a folder.

On resume every part-file is checked (:func:`check_parts`): one that is unreadable, fails
its checksum or holds other designs than its chunk's (another chunk's number or design ids,
e.g. a copy) is reported and its chunk computed again, the new file replacing it. Anything
else in the folder that a dataset reader would take for results (another file or folder whose
name does not start with "." or "_", a part number beyond the sweep) is refused rather than
silently mixed in or deleted; so is a folder of another spec (different hash). Nothing in the
folder is ever deleted except this module's own temporary files.
"""

from __future__ import annotations

import fcntl
import hashlib
import json
import os
import re
import stat
import uuid
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pyarrow as pa
import pyarrow.parquet as pq

from ...errors import InputError
from .spec import SweepSpec

MANIFEST = "_sweep.json"
LOCK = "_sweep.lock"
HASH_KEY = b"regen_suspension.spec_hash"
CHUNK_KEY = b"regen_suspension.chunk"
IDS_KEY = b"regen_suspension.design_ids"  # "first-last", inclusive
CHECKSUM_KEY = b"regen_suspension.sha256"
_PART = re.compile(r"^part-(\d{6,})\.parquet$")
# Temporary files of _write_atomic: ".<final name>.<32 hex digits>.tmp".
_TEMP = re.compile(r"^\.(part-\d{6,}\.parquet|_sweep\.json)\.[0-9a-f]{32}\.tmp$")


class ResultStoreError(InputError):
    """A results folder that cannot be used for this sweep (other spec, damaged, busy)."""


def part_name(chunk: int) -> str:
    return f"part-{chunk:06d}.parquet"


def part_chunks(folder: Path, n_chunks: int) -> set[int]:
    """Chunks (< ``n_chunks``) that have a file of their part name in ``folder`` (unchecked)."""
    if not folder.is_dir():
        return set()
    chunks = set()
    for path in folder.iterdir():
        match = _PART.match(path.name)
        if match and path.name == part_name(int(match.group(1))) and path.is_file():
            chunks.add(int(match.group(1)))
    return {c for c in chunks if c < n_chunks}


def data_checksum(table: pa.Table) -> str:
    """SHA-256 (hex) of a table's data: for each column in order, its name and type, then its
    values (int64/float64 as little-endian 8-byte numbers, strings as a JSON list)."""
    digest = hashlib.sha256()
    for field, column in zip(table.schema, table.columns, strict=True):
        digest.update(f"{field.name}\0{field.type}\0".encode())
        if pa.types.is_string(field.type):
            digest.update(json.dumps(column.to_pylist()).encode())
        else:
            values = column.to_numpy()
            digest.update(values.astype(values.dtype.newbyteorder("<"), copy=False).tobytes())
    return digest.hexdigest()


def _fsync_folder(folder: Path) -> None:
    fd = os.open(folder, os.O_RDONLY)
    try:
        os.fsync(fd)
    finally:
        os.close(fd)


def _write_atomic(path: Path, write, check=None) -> None:
    """Write through ``write(tmp_path)`` to a hidden temporary file, ``check(tmp_path)`` it,
    fsync and rename it into place (then fsync the folder, so the rename is durable)."""
    tmp = path.with_name(f".{path.name}.{uuid.uuid4().hex}.tmp")
    try:
        write(tmp)
        if check is not None:
            check(tmp)
        with open(tmp, "rb") as f:
            os.fsync(f.fileno())
        os.replace(tmp, path)
    finally:
        tmp.unlink(missing_ok=True)
    _fsync_folder(path.parent)


@dataclass(frozen=True)
class Layout:
    """What a results folder must hold: the spec hash, the designs and their chunking, the
    columns (name, type). From a spec, or from the folder's manifest."""

    spec_hash: str
    n_designs: int
    chunk_size: int
    columns: tuple[tuple[str, str], ...]

    @classmethod
    def of(cls, spec: SweepSpec, schema: pa.Schema) -> Layout:
        columns = tuple((f.name, str(f.type)) for f in schema)
        return cls(spec.hash, spec.n_designs, spec.chunk_size, columns)

    @classmethod
    def from_manifest(cls, path: Path) -> Layout:
        try:
            data = json.loads(path.read_text(encoding="utf-8"))
            layout = cls(
                data["spec_hash"],
                data["n_designs"],
                data["chunk_size"],
                tuple((c["name"], c["type"]) for c in data["columns"]),
            )
            if not (
                isinstance(layout.spec_hash, str)
                and all(type(v) is int and v > 0 for v in (layout.n_designs, layout.chunk_size))
                and all(isinstance(v, str) for c in layout.columns for v in c)
            ):
                raise TypeError("wrong types")
        except FileNotFoundError:
            raise
        except (ValueError, KeyError, TypeError, OSError) as err:
            raise ResultStoreError(
                f"{path}: unreadable manifest ({type(err).__name__}: {err}); use another --out "
                "folder, or delete the folder to start over"
            ) from None
        return layout

    @property
    def n_chunks(self) -> int:
        return -(-self.n_designs // self.chunk_size)

    def design_ids(self, chunk: int) -> range:
        start = chunk * self.chunk_size
        return range(start, min(start + self.chunk_size, self.n_designs))


def check_part(path: Path, chunk: int, layout: Layout) -> tuple[str | None, pa.Table | None]:
    """(why the part-file ``path`` is not chunk ``chunk`` of ``layout``, None) or (None, its
    table)."""
    try:
        table = pq.read_table(path)
    except Exception as err:  # any failure to decode (whatever pyarrow raises) is unreadable
        why = str(err).split(f"{path}': ")[-1]  # without pyarrow's repetition of the path
        return f"unreadable ({type(err).__name__}: {why})", None
    meta = table.schema.metadata or {}
    ids = layout.design_ids(chunk)
    expected = {
        HASH_KEY: layout.spec_hash,
        CHUNK_KEY: str(chunk),
        IDS_KEY: f"{ids.start}-{ids.stop - 1}",
    }
    for key, value in expected.items():
        if meta.get(key) != value.encode():
            got = meta.get(key, b"nothing").decode(errors="replace")
            return f"records {key.decode()} {got[:80]}, expected {value}", None
    if tuple((f.name, str(f.type)) for f in table.schema) != layout.columns:
        return "has other columns than this sweep's results", None
    if any(c.null_count for c in table.columns):
        return "has missing values", None
    if meta.get(CHECKSUM_KEY) != data_checksum(table).encode():
        return "its data do not match its SHA-256 checksum (the file is damaged)", None
    if not np.array_equal(table.column("design_id").to_numpy(), np.arange(ids.start, ids.stop)):
        return f"does not hold design ids {ids.start}..{ids.stop - 1}", None
    return None, table


def _shown(names: list[str]) -> str:
    return ", ".join(names[:5]) + (", ..." if len(names) > 5 else "")


def check_parts(folder: Path, layout: Layout, keep_tables: bool = False):
    """Check every part-file of ``folder``: returns (finished chunk -> table or None,
    damaged chunk -> why). Raises ResultStoreError on entries that are not this sweep's
    part-files but that a dataset reader would read (names not starting with "." or "_")."""
    finished, damaged, foreign = {}, {}, []
    for path in sorted(folder.iterdir()):
        name = path.name
        if name.startswith((".", "_")):  # ours (manifest, lock, temporaries) or hidden
            continue
        match = _PART.match(name)
        chunk = int(match.group(1)) if match else -1
        if (
            not 0 <= chunk < layout.n_chunks
            or name != part_name(chunk)
            or not stat.S_ISREG(path.lstat().st_mode)
        ):
            foreign.append(name)
            continue
        problem, table = check_part(path, chunk, layout)
        if problem is None:
            finished[chunk] = table if keep_tables else None
        else:
            damaged[chunk] = f"{path}: {problem}"
    if foreign:
        raise ResultStoreError(
            f"{folder}: {_shown(foreign)}: not part-files of this sweep ({layout.n_chunks} "
            "chunks), but dataset readers would read them as results; move them out of the "
            "folder"
        )
    return finished, damaged


class ResultStore:
    """The results folder of one sweep; use as a context manager (holds the folder's lock)."""

    def __init__(self, folder: str | os.PathLike, spec: SweepSpec, schema: pa.Schema):
        self.folder = Path(folder)
        self.spec = spec
        self.schema = schema.with_metadata({HASH_KEY: spec.hash.encode()})
        self.layout = Layout.of(spec, schema)
        self._lock_fd: int | None = None

    def __enter__(self) -> ResultStore:
        if self.folder.exists() and not self.folder.is_dir():
            raise ResultStoreError(f"{self.folder}: exists and is not a results folder")
        # Before creating anything in it: a folder of other files is not ours to write into.
        if self.folder.is_dir() and not (self.folder / MANIFEST).exists():
            self._refuse_foreign()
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
            for stale in self.folder.iterdir():
                if _TEMP.match(stale.name) and stale.is_file():
                    stale.unlink()  # a file that was being written when a run died
        except BaseException:
            self.__exit__(None, None, None)
            raise
        return self

    def __exit__(self, *exc) -> None:
        if self._lock_fd is not None:
            fcntl.flock(self._lock_fd, fcntl.LOCK_UN)
            os.close(self._lock_fd)
            self._lock_fd = None

    def _refuse_foreign(self) -> None:
        others = [p.name for p in sorted(self.folder.iterdir())]
        others = [n for n in others if n != LOCK and not _TEMP.match(n)]
        if others:
            raise ResultStoreError(
                f"{self.folder}: not empty ({_shown(others)}) and not a sweep results folder "
                f"(no {MANIFEST}); give an empty or new --out folder"
            )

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
            self._refuse_foreign()  # again, now under the lock
            text = json.dumps(self._manifest(), indent=2) + "\n"
            _write_atomic(path, lambda tmp: tmp.write_text(text, encoding="utf-8"))
            return
        stored = Layout.from_manifest(path)
        if stored.spec_hash != self.spec.hash:
            raise ResultStoreError(
                f"{self.folder} holds results of a different sweep (spec hash "
                f"{stored.spec_hash[:12]}..., this spec {self.spec.hash[:12]}...): the spec, its "
                "base vehicle or the program version changed since they were written. Use "
                "another --out folder, or delete the folder to start over"
            )
        if stored != self.layout:
            raise ResultStoreError(
                f"{path}: records another layout (designs, chunks or columns) than this spec's "
                "under the same spec hash: the manifest was edited; use another --out folder, or "
                "delete the folder to start over"
            )

    def scan(self) -> tuple[set[int], dict[int, str]]:
        """(chunks finished and checked, damaged chunk -> why: to be computed again)."""
        finished, damaged = check_parts(self.folder, self.layout)
        return set(finished), damaged

    def write_chunk(self, chunk: int, columns: dict) -> None:
        """Write one chunk's rows (column name -> array, in schema order) atomically."""
        table = pa.Table.from_pydict(
            {f.name: columns[f.name] for f in self.schema}, schema=self.schema
        )
        ids = self.layout.design_ids(chunk)
        if not np.array_equal(table.column("design_id").to_numpy(), np.arange(ids.start, ids.stop)):
            raise InputError(f"chunk {chunk} must hold design ids {ids.start}..{ids.stop - 1}")
        table = table.replace_schema_metadata(
            {
                **table.schema.metadata,
                CHUNK_KEY: str(chunk).encode(),
                IDS_KEY: f"{ids.start}-{ids.stop - 1}".encode(),
                CHECKSUM_KEY: data_checksum(table).encode(),
            }
        )

        def check(tmp: Path) -> None:  # read back what was written before it counts
            problem, _ = check_part(tmp, chunk, self.layout)
            if problem is not None:
                raise ResultStoreError(f"{tmp}: just written, but {problem}")

        _write_atomic(self.folder / part_name(chunk), lambda tmp: pq.write_table(table, tmp), check)


def read_results(folder: str | os.PathLike) -> pa.Table:
    """All finished rows of a results folder, sorted by design_id, every part-file checked.

    Parameters
    ----------
    folder : str or os.PathLike
        The results folder of a sweep.

    Returns
    -------
    pyarrow.Table
        One row per design.

    Raises
    ------
    ResultStoreError
        The folder is not a results folder, has no finished chunks, or holds a damaged or
        foreign part-file (rerunning the sweep recomputes damaged ones).
    """
    folder = Path(folder)
    try:
        layout = Layout.from_manifest(folder / MANIFEST)
    except FileNotFoundError:
        raise ResultStoreError(f"{folder}: not a sweep results folder (no {MANIFEST})") from None
    finished, damaged = check_parts(folder, layout, keep_tables=True)
    if damaged:
        raise ResultStoreError(
            "; ".join(damaged[c] for c in sorted(damaged))
            + ": rerun the sweep to compute these chunks again"
        )
    if not finished:
        raise ResultStoreError(f"{folder}: no finished chunks yet")
    # Chunks are disjoint blocks of ids, so concatenating them in chunk order sorts by id.
    tables = [finished[c] for c in sorted(finished)]
    keep = {HASH_KEY: layout.spec_hash.encode()}  # not the first chunk's number and checksum
    return pa.concat_tables(t.replace_schema_metadata(keep) for t in tables)
