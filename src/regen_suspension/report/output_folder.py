"""The paper job's output folder: it replaces its own files and never touches anyone else's.

The folder's ``manifest.json`` lists every file a run wrote, with its SHA-256::

    {"generator": "regen-suspension paper", "format": 2, "complete": true,
     "files": {"report.md": "<sha256>", "figures/fig02_modes.png": "<sha256>", ...}}

A run first lists the files it is about to write (``"complete": false``, hashes null), so
the files of a run that dies half-way are still known to be its own; the finished run
records their hashes. The rules (:class:`OutputFolder`):

- a re-run deletes the files the previous run listed, and nothing else: a listed file whose
  content no longer matches its hash (edited since) is refused, not deleted;
- a file the job would write that is not listed (someone else's ``report.md``) is refused,
  never overwritten, even with ``force``;
- a non-empty folder without a manifest needs ``force`` (the job then writes beside the
  files there);
- a manifest that is not valid JSON, not ours (generator/format), or lists a path that is
  absolute, leaves the folder, is not one the job writes, or passes through a symlink, is
  refused before anything is deleted.

Every check runs before the first file is deleted or written.
"""

from __future__ import annotations

import hashlib
import json
import os
import re
import stat
import uuid
from pathlib import Path, PurePosixPath

from ..errors import InputError

MANIFEST = "manifest.json"
GENERATOR = "regen-suspension paper"
FORMAT = 2
# The only files the job writes (relative to the folder): a manifest listing anything else
# is not ours.
_OUR_PATHS = re.compile(r"report\.(md|html)|figures/[\w.-]+\.png|data/[\w.-]+\.csv", re.ASCII)
_SHA256 = re.compile(r"[0-9a-f]{64}")


class OutputFolderError(InputError):
    """The output folder cannot be written without losing a file the job did not write."""


def sha256_of(path: Path) -> str:
    digest = hashlib.sha256()
    with open(path, "rb") as f:
        for block in iter(lambda: f.read(1 << 20), b""):
            digest.update(block)
    return digest.hexdigest()


def _is_link_or_special(path: Path, want_dir: bool) -> bool:
    mode = path.lstat().st_mode
    return not (stat.S_ISDIR(mode) if want_dir else stat.S_ISREG(mode))


class OutputFolder:
    """``open()`` checks the folder and its manifest, ``prepare(paths)`` checks the files to be
    written and removes the previous run's, ``finish(paths)`` records what was written."""

    def __init__(self, folder: str | os.PathLike, *, force: bool = False):
        self.folder = Path(folder)
        self.force = force
        self.previous: dict[str, str | None] = {}  # relative path -> SHA-256 (None: unknown)

    @property
    def manifest(self) -> Path:
        return self.folder / MANIFEST

    def open(self) -> OutputFolder:
        folder = self.folder
        if folder.exists() and not folder.is_dir():
            raise OutputFolderError(f"output folder {folder} exists and is not a folder")
        folder.mkdir(parents=True, exist_ok=True)
        if os.path.lexists(self.manifest):
            self.previous = self._read_manifest()
            self._check_unchanged()
        elif any(folder.iterdir()) and not self.force:
            shown = ", ".join(sorted(p.name for p in folder.iterdir())[:5])
            raise OutputFolderError(
                f"output folder {folder} is not empty ({shown}, ...) and holds no {MANIFEST} of "
                f"{GENERATOR}: give an empty or new --out folder, or --force to write beside "
                "these files (none of them is overwritten or deleted)"
            )
        return self

    def _refuse(self, why: str) -> OutputFolderError:
        return OutputFolderError(
            f"{self.manifest}: {why}; it is not a manifest written by {GENERATOR}, so nothing "
            "was deleted: move it away (and the files it lists, if they are yours to drop) or "
            "use another --out folder"
        )

    def _read_manifest(self) -> dict[str, str | None]:
        if _is_link_or_special(self.manifest, want_dir=False):
            raise self._refuse("is a symlink or not a regular file")
        try:
            data = json.loads(self.manifest.read_text(encoding="utf-8"))
        except (OSError, UnicodeDecodeError, ValueError) as err:
            raise self._refuse(f"unreadable ({err})") from None
        if not isinstance(data, dict):
            raise self._refuse("not a JSON object")
        if data.get("generator") != GENERATOR:
            raise self._refuse('its "generator" is not "regen-suspension paper"')
        if data.get("format") != FORMAT or set(data) != {
            "generator",
            "format",
            "complete",
            "files",
        }:
            raise self._refuse(f"not format {FORMAT} (keys generator, format, complete, files)")
        files, complete = data["files"], data["complete"]
        if not isinstance(files, dict) or not isinstance(complete, bool):
            raise self._refuse('"files" must be an object and "complete" true or false')
        for relative, digest in files.items():
            self._check_listed(relative, digest, complete)
        return files

    def _check_listed(self, relative, digest, complete: bool) -> None:
        if not isinstance(relative, str):
            raise self._refuse(f"lists {relative!r}, which is not a path")
        parts = PurePosixPath(relative).parts
        if relative.startswith(("/", "\\")) or ".." in parts or ":" in relative:
            raise self._refuse(f"lists {relative!r}, which is outside the folder")
        if not _OUR_PATHS.fullmatch(relative):
            raise self._refuse(f"lists {relative!r}, which is not a file the job writes")
        pending = digest is None and not complete  # a run that did not finish
        if not pending and not (isinstance(digest, str) and _SHA256.fullmatch(digest)):
            raise self._refuse(f"lists {relative!r} with {digest!r}, not a SHA-256")
        parent = PurePosixPath(relative).parent
        if parent.name and os.path.lexists(self.folder / parent):
            if _is_link_or_special(self.folder / parent, want_dir=True):
                raise self._refuse(f"lists {relative!r}, but {parent} is a symlink or not a folder")
        path = self.folder / relative
        if os.path.lexists(path) and _is_link_or_special(path, want_dir=False):
            raise self._refuse(f"lists {relative!r}, which is a symlink or not a regular file")

    def _check_unchanged(self) -> None:
        changed = [
            rel
            for rel, digest in self.previous.items()
            if digest is not None
            and (self.folder / rel).exists()
            and sha256_of(self.folder / rel) != digest
        ]
        if changed:
            raise OutputFolderError(
                f"{self.folder}: {', '.join(sorted(changed))} changed since {GENERATOR} wrote "
                "them; nothing was deleted: move them away or use another --out folder"
            )

    def _relative(self, path: Path) -> str:
        return Path(path).relative_to(self.folder).as_posix()

    def prepare(self, paths) -> None:
        """Check that writing ``paths`` loses no foreign file, delete the previous run's files
        and record ``paths`` as this run's (incomplete) before anything is written."""
        planned = sorted({self._relative(p) for p in paths})
        foreign = []
        for rel in planned:
            parent = PurePosixPath(rel).parent
            folder = self.folder / parent
            if parent.name and os.path.lexists(folder) and _is_link_or_special(folder, True):
                foreign.append(f"{parent} (a symlink or not a folder)")
            elif os.path.lexists(self.folder / rel) and rel not in self.previous:
                foreign.append(rel)
        if foreign:
            raise OutputFolderError(
                f"{self.folder}: {', '.join(foreign)}: not written by {GENERATOR} (not in its "
                f"{MANIFEST}), and the job would overwrite them; nothing was written: move them "
                "away or use another --out folder"
            )
        self._check_unchanged()  # again: the computation took a while
        for rel in self.previous:
            (self.folder / rel).unlink(missing_ok=True)
        for sub in {PurePosixPath(rel).parent for rel in self.previous} - {PurePosixPath(".")}:
            d = self.folder / sub
            if d.is_dir() and not any(d.iterdir()):
                d.rmdir()
        self.previous = dict.fromkeys(planned)
        self._write(complete=False)

    def finish(self, paths) -> None:
        """Record the SHA-256 of every file written (``paths``, as given to :meth:`prepare`)."""
        self.previous = {self._relative(p): sha256_of(Path(p)) for p in paths}
        self._write(complete=True)

    def _write(self, complete: bool) -> None:
        data = {"generator": GENERATOR, "format": FORMAT, "complete": complete}
        data["files"] = dict(sorted(self.previous.items()))
        tmp = self.folder / f".{MANIFEST}.{uuid.uuid4().hex}.tmp"
        try:
            tmp.write_text(json.dumps(data, indent=1) + "\n", encoding="utf-8")
            os.replace(tmp, self.manifest)
        finally:
            tmp.unlink(missing_ok=True)
