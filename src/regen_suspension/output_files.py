"""The one rule of every command that writes files: nothing is replaced without ``--force``.

A command checks its outputs before it computes anything (so a refusal costs nothing):

- a file it would write that already exists is refused unless the user gave ``--force``;
- a single output file (``--out FILE.fmu``, ``--plot FILE.png``) needs an existing folder: a
  command never creates folders the user did not name;
- an output folder (``--out DIR``) is created if missing (it is the folder the user named);
  files in it that the command does not write are never touched.

The paper job (``report/output_folder.py``) applies the same rule through its manifest: it
replaces only the files its previous run listed.
"""

from __future__ import annotations

from collections.abc import Iterable
from pathlib import Path

from .errors import InputError


class OutputExistsError(InputError):
    """An output file exists, or its folder does not; nothing was written."""


def _refuse_existing(paths: list[Path], force: bool) -> None:
    existing = [p for p in paths if p.exists() or p.is_symlink()]
    if existing and not force:
        shown = ", ".join(str(p) for p in existing)
        raise OutputExistsError(
            f"{shown} already exist{'s' if len(existing) == 1 else ''}; nothing was written: "
            "give another output path, or --force to replace "
            f"{'it' if len(existing) == 1 else 'them'}"
        )
    for path in existing:
        if path.is_dir():
            raise OutputExistsError(f"{path} is a folder, not a file it can write")


def check_output_file(path: str | Path, *, force: bool, suffix: str | None = None) -> Path:
    """Check that ``path`` may be written: ``suffix`` (e.g. ``".png"``) if given, an existing
    folder, and no existing file unless ``force``.

    Parameters
    ----------
    path : str or Path
        The file the command will write.
    force : bool
        Whether the user allowed replacing an existing file (``--force``).
    suffix : str, optional
        The only file type the command can write, with its dot.

    Returns
    -------
    Path
        ``path`` as a Path.

    Raises
    ------
    OutputExistsError
        If the file exists (without ``force``), its folder does not exist, or the suffix is
        not ``suffix``.
    """
    path = Path(path)
    if suffix is not None and path.suffix.lower() != suffix:
        raise OutputExistsError(f"{path}: the file must end in {suffix} (it is written as such)")
    if not path.parent.is_dir():
        raise OutputExistsError(
            f"{path}: the folder {path.parent} does not exist (create it first; folders are "
            "only made when named as an --out folder)"
        )
    _refuse_existing([path], force)
    return path


def check_output_folder(folder: str | Path, names: Iterable[str], *, force: bool) -> Path:
    """Check that none of the files ``names`` the command writes into ``folder`` exists (unless
    ``force``); the command creates the folder when it writes.

    Parameters
    ----------
    folder : str or Path
        The output folder the user named (``--out DIR``).
    names : iterable of str
        The file names the command writes into the folder.
    force : bool
        Whether the user allowed replacing existing files of those names (``--force``).

    Returns
    -------
    Path
        ``folder`` as a Path.

    Raises
    ------
    OutputExistsError
        If ``folder`` is a file, or one of the files exists (without ``force``).
    """
    folder = Path(folder)
    if folder.exists() and not folder.is_dir():
        raise OutputExistsError(f"output folder {folder} exists and is not a folder")
    _refuse_existing([folder / name for name in names], force)
    return folder
