"""Helpers for validating and writing TOML data files (vehicle files, sweep specs).

Both file kinds are read with ``tomllib`` as plain data and validated by collecting every
problem as a message; these are the pieces they share.
"""

from __future__ import annotations

import os
import stat
import tomllib

from .errors import InputError

# Sign rules of numeric fields, as written in error messages ("must be > 0").
POSITIVE = "> 0"
NON_NEGATIVE = ">= 0"


def sign_ok(rule: str | None, value: float) -> bool:
    """Whether ``value`` obeys ``rule`` (POSITIVE, NON_NEGATIVE or None for any sign)."""
    return rule is None or (value > 0.0 if rule == POSITIVE else value >= 0.0)


class DataFileError(InputError):
    """A data file (or parsed dict) with problems; ``problems`` lists all of them."""

    def __init__(self, path: str, problems: list[str]):
        self.path = path
        self.problems = list(problems)
        lines = "".join(f"\n  - {p}" for p in self.problems)
        super().__init__(f"{path}: {len(self.problems)} problem(s):{lines}")

    def __reduce__(self):
        # Keep it picklable (e.g. raised inside a multiprocessing sweep worker).
        return (type(self), (self.path, self.problems))


def read_toml(path: str | os.PathLike, error: type[DataFileError]) -> tuple[str, dict]:
    """(path as str, parsed data); a file that cannot be read or parsed raises
    ``error(path, [problem])`` (VehicleFileError, SweepSpecError). Only regular files are
    read: a folder, FIFO or device is refused without waiting on it."""
    source = os.fspath(path)
    try:
        # O_NONBLOCK: opening a FIFO with no writer returns at once instead of hanging.
        fd = os.open(source, os.O_RDONLY | getattr(os, "O_NONBLOCK", 0))
    except FileNotFoundError:
        raise error(source, ["file not found"]) from None
    except OSError as e:
        raise error(source, [f"cannot read file: {e.strerror or e}"]) from None
    mode = os.fstat(fd).st_mode
    if not stat.S_ISREG(mode):
        os.close(fd)
        kind = "a folder" if stat.S_ISDIR(mode) else "not a regular file"
        raise error(source, [f"cannot read file: it is {kind}"])
    with os.fdopen(fd, "rb") as f:
        try:
            return source, tomllib.load(f)
        except OSError as e:
            raise error(source, [f"cannot read file: {e.strerror or e}"]) from None
        except UnicodeDecodeError as e:
            raise error(source, [f"not UTF-8 text: {e}"]) from None
        except tomllib.TOMLDecodeError as e:
            raise error(source, [f"TOML syntax error: {e}"]) from None
        except RecursionError:  # tomllib parses nested arrays/tables recursively
            raise error(source, ["TOML nesting too deep (arrays or inline tables)"]) from None


def toml_string(text: str) -> str:
    """A TOML basic string (escapes quote, backslash and the control characters TOML forbids)."""
    out = []
    for ch in text:
        if ch in '"\\':
            out.append("\\" + ch)
        elif ord(ch) < 0x20 or ord(ch) == 0x7F:
            out.append(f"\\u{ord(ch):04X}")
        else:
            out.append(ch)
    return '"' + "".join(out) + '"'


def describe(value: object) -> str:
    """A TOML-flavoured description of a value for error messages."""
    if isinstance(value, bool):
        return f"boolean {str(value).lower()}"
    if isinstance(value, int | float):
        return repr(value)
    if isinstance(value, str):
        return f"string {toml_string(value)}"
    if isinstance(value, dict):
        return "a table"
    if isinstance(value, list):
        return "an array"
    return f"{type(value).__name__} {value}"


def table(container: dict, key: str, where: str, hint: str, problems: list[str]) -> dict | None:
    """``container[key]`` (default: an empty table) if it is a table, else None (reported)."""
    value = container.get(key, {})
    if not isinstance(value, dict):
        problems.append(f'{where}: key "{key}": must be a table ({hint}), got {describe(value)}')
        return None
    return value


def required_table(data: dict, key: str, keys_hint: str, problems: list[str]) -> dict | None:
    """Top-level table ``[key]``: None (reported) if it is missing or not a table.
    ``keys_hint`` says what it must hold, e.g. 'keys "mass", "roll_inertia"'."""
    if key not in data:
        problems.append(f"missing table [{key}] ({keys_hint})")
        return None
    return table(data, key, "top level", f"[{key}]", problems)


def check_keys(table: dict, allowed: frozenset[str], where: str, problems: list[str]) -> None:
    """Append a problem for every key of ``table`` not in ``allowed``."""
    for key in table:
        if key not in allowed:
            expected = ", ".join(f'"{k}"' for k in sorted(allowed))
            problems.append(f'{where}: unknown key "{key}" (expected one of {expected})')
