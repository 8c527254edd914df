"""The one TOML validator of rlvstab: vehicle, mission, campaign and allocation files.

Every problem raises :class:`rlvstab.errors.ConfigError` in one form, printed by the CLI as
one line (exit code 2)::

    <file or flag>: <dotted key>: <what is wrong with the value>; allowed: <what is allowed>

A table is described by a list of :class:`Field` (key, type, range, unit, default);
:func:`read_section` checks, in order, unknown keys (listing the allowed ones), missing
keys, type (booleans are not numbers), finiteness and range, and converts units once, at
load: a key with the unit token ``deg`` (``*_deg``, ``*_deg_s``) is returned in radians
under the name with ``rad`` (``tvc_max_deg`` -> ``tvc_max_rad``, ``rate_deg_s`` ->
``rate_rad_s``).  Python 3.11+ parses with :mod:`tomllib`, 3.10 with ``tomli``.
"""

from __future__ import annotations

import math
import numbers
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Callable, Mapping, Sequence

from rlvstab.errors import ConfigError
from rlvstab.units import DEG

try:  # Python >= 3.11
    import tomllib
except ModuleNotFoundError:  # pragma: no cover - Python 3.10
    import tomli as tomllib

__all__ = ["Field", "read_toml", "load_toml", "read_section", "check_keys", "table",
           "bad_value", "si_name", "MISSING"]

#: Marker of "no default": the key is required.
MISSING: Any = object()


def bad_value(source: str | None, key: str | None, problem: str, allowed: str,
              value: Any = None) -> ConfigError:
    """The one error form: ``source: key: problem; allowed: allowed``.

    Parameters
    ----------
    source : str or None
        File path or command-line flag.
    key : str or None
        Dotted key inside the file.
    problem : str
        What is wrong, naming the value (e.g. ``"value -1 out of range"``).
    allowed : str
        What is allowed.
    value : object
        The offending value (kept on the exception).
    """
    return ConfigError(f"{problem}; allowed: {allowed}", source=source, key=key, value=value)


def read_toml(path, label: str = "configuration file") -> tuple[dict, bytes]:
    """Read and parse a TOML file, returning its content and its raw bytes.

    Parameters
    ----------
    path : str or os.PathLike
        File to read.
    label : str
        What the file is ("vehicle file", "mission file"), used in error messages.

    Returns
    -------
    (dict, bytes)
        Parsed TOML document and the file's bytes (for hashing).

    Raises
    ------
    ConfigError
        File missing/unreadable, not UTF-8, or malformed TOML (message gives line/column).
    """
    p = Path(path)
    try:
        raw = p.read_bytes()
    except FileNotFoundError:
        raise ConfigError(f"{label} not found", source=str(path)) from None
    except IsADirectoryError:
        raise ConfigError(f"{label} is a directory; a TOML file is expected",
                          source=str(path)) from None
    except OSError as exc:
        raise ConfigError(f"cannot read {label}: {exc.strerror}", source=str(path)) from None
    try:
        text = raw.decode("utf-8")
    except UnicodeDecodeError as exc:
        raise ConfigError(f"{label} is not UTF-8 text (byte {exc.start}); TOML must be UTF-8",
                          source=str(path)) from None
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise ConfigError(f"malformed TOML in {label}: {exc}", source=str(path)) from None
    return data, raw


def load_toml(path, label: str = "configuration file") -> dict:
    """Parse a TOML file into a dict (:func:`read_toml` without the bytes)."""
    return read_toml(path, label)[0]


def si_name(key: str) -> str:
    """Name of a key's value once converted: the unit token ``deg`` becomes ``rad``."""
    parts = key.split("_")
    return "_".join("rad" if p == "deg" else p for p in parts) if "deg" in parts[1:] else key


@dataclass(frozen=True)
class Field:
    """Declarative description of one TOML key.

    Parameters
    ----------
    key : str
        TOML key (keys with the unit token ``deg`` are converted to radians).
    kind : {"number", "integer", "string", "choice", "bool", "list"}
        Expected type.  Integers are accepted as numbers, booleans are not; ``choice`` is a
        string out of ``choices``; ``list`` a list of finite numbers that ``rule`` accepts
        (returned as a tuple of floats).
    lo, hi : float, optional
        Range bounds (as written in the file, e.g. degrees).
    lo_open, hi_open : bool
        Whether the bounds are exclusive.
    unit : str
        Unit shown in messages.
    default : object
        Value used when the key is absent (returned as given, already in SI); absent and
        no default is an error.
    choices : tuple of str
        Allowed strings of a ``choice``.
    rule : callable, optional
        ``rule(list) -> bool``, the condition on a ``list`` as a whole (default: not
        empty).
    rule_text : str
        What ``rule`` allows, for messages (a ``list``).
    """

    key: str
    kind: str = "number"
    lo: float | None = None
    hi: float | None = None
    lo_open: bool = False
    hi_open: bool = False
    unit: str = ""
    default: Any = MISSING
    choices: tuple = ()
    rule: Callable[[list], bool] | None = None
    rule_text: str = ""

    def allowed(self) -> str:
        """Human-readable description of the allowed values."""
        if self.kind == "string":
            return "a non-empty string"
        if self.kind == "choice":
            return ", ".join(self.choices)
        if self.kind == "bool":
            return "true or false"
        if self.kind == "list":
            return self.rule_text or "a non-empty list of finite numbers"
        what = "an integer" if self.kind == "integer" else "a finite number"
        u = f" {self.unit}" if self.unit else ""
        if self.lo is not None and self.hi is not None:
            lb = "(" if self.lo_open else "["
            rb = ")" if self.hi_open else "]"
            return f"{what} in {lb}{self.lo:g}, {self.hi:g}{rb}{u}"
        if self.lo is not None:
            return f"{what} {'>' if self.lo_open else '>='} {self.lo:g}{u}"
        if self.hi is not None:
            return f"{what} {'<' if self.hi_open else '<='} {self.hi:g}{u}"
        return f"{what}{(' in' + u) if u else ''}"

    def check(self, value, source: str | None, dotted: str | None):
        """Validate one value; return it (float for numbers, radians for ``deg`` keys)."""
        if self.kind in ("string", "choice"):
            if not isinstance(value, str) or not value.strip():
                raise self._wrong_type(value, source, dotted)
            if self.kind == "choice" and value not in self.choices:
                raise bad_value(source, dotted, f"{value!r} is not allowed", self.allowed(),
                                value)
            return value
        if self.kind == "bool":
            if not isinstance(value, bool):
                raise self._wrong_type(value, source, dotted)
            return value
        if self.kind == "list":
            return self._check_list(value, source, dotted)
        if isinstance(value, bool) or not isinstance(value, numbers.Real):
            raise self._wrong_type(value, source, dotted)
        if self.kind == "integer" and not isinstance(value, numbers.Integral):
            raise bad_value(source, dotted, f"value {value!r} is not an integer",
                            self.allowed(), value)
        x = float(value)
        if not math.isfinite(x):
            raise bad_value(source, dotted, f"value {value!r} is not finite", self.allowed(),
                            value)
        if not self.in_range(x):
            raise bad_value(source, dotted, f"value {value!r} out of range", self.allowed(),
                            value)
        if self.kind == "integer":
            return int(value)
        return x * DEG if si_name(self.key) != self.key else x

    def _check_list(self, value, source, dotted) -> tuple:
        if (not isinstance(value, list)
                or not all(isinstance(x, numbers.Real) and not isinstance(x, bool)
                           and math.isfinite(x) for x in value)
                or not (self.rule or bool)(value)):
            raise bad_value(source, dotted, f"value {value!r} is not one", self.allowed(),
                            value)
        return tuple(float(x) for x in value)

    def in_range(self, x: float) -> bool:
        """Whether ``x`` (as written in the file) lies within the bounds."""
        if self.lo is not None and (x <= self.lo if self.lo_open else x < self.lo):
            return False
        return not (self.hi is not None and (x >= self.hi if self.hi_open else x > self.hi))

    def _wrong_type(self, value, source, dotted) -> ConfigError:
        return bad_value(source, dotted, f"wrong type {type(value).__name__} = {value!r}",
                         self.allowed(), value)


def check_keys(table_: Mapping, allowed: Sequence[str], source: str | None,
               section: str = "") -> None:
    """Raise on the first key of ``table_`` not in ``allowed`` (listing the allowed ones)."""
    for key in table_:
        if key not in allowed:
            where = f" in [{section}]" if section else ""
            raise bad_value(source, f"{section}.{key}" if section else key,
                            f"unknown key {key!r}{where}", ", ".join(allowed), table_[key])


def table(doc: Mapping, section: str, source: str | None, *, required: bool = True,
          needs: str = "", dotted: str | None = None) -> dict | None:
    """The sub-table ``doc[section]`` (a dict), ``None`` when absent and not required.

    ``dotted`` is its full name in messages (default ``section``).

    Raises
    ------
    ConfigError
        Missing and required (naming ``needs``, the keys expected), or not a table.
    """
    value = doc.get(section, MISSING)
    dotted = dotted or section
    if value is MISSING:
        if not required:
            return None
        raise bad_value(source, dotted, f"missing section [{dotted}]",
                        f"a table with {needs}" if needs else "a table", None)
    if not isinstance(value, dict):
        raise bad_value(source, dotted, f"[{dotted}] is a {type(value).__name__} = "
                        f"{value!r}", "a table", value)
    return value


def read_section(doc: Mapping, section: str, fields: Sequence[Field], source: str | None,
                 *, required: bool = True, subtables: Sequence[str] = ()) -> dict:
    """Validate one TOML table against its field list.

    Parameters
    ----------
    doc : Mapping
        Parsed TOML document (or the parent table).
    section : str
        Table name (``""`` for the keys of ``doc`` itself, which are then not checked for
        unknowns); may be dotted (``"dispersions.isp_s"``): only its last part is looked
        up in ``doc``, the whole is used in messages.
    fields : sequence of Field
        Allowed keys.
    source : str
        File name for error messages.
    required : bool
        Whether a missing table is an error.
    subtables : sequence of str
        Keys of the table that are sub-tables read on their own (e.g. ``convex`` of
        ``[recovery.convex]``): allowed, not returned.

    Returns
    -------
    dict
        ``{si_name(key): value}``: ``deg`` keys converted to radians under their ``rad``
        name, defaults filled in.

    Raises
    ------
    ConfigError
        Unknown key (checked first, listing the allowed keys), missing key, bad value.
    """
    if section:
        name = section.rpartition(".")[2]
        found = table(doc, name, source, required=required, dotted=section,
                      needs=", ".join(f.key for f in fields))
        tab = {} if found is None else found
        check_keys(tab, [f.key for f in fields] + list(subtables), source, section)
    else:
        tab = doc
    out = {}
    for f in fields:
        dotted = f"{section}.{f.key}" if section else f.key
        if f.key in tab:
            val = f.check(tab[f.key], source, dotted)
        elif f.default is not MISSING:
            val = f.default
        else:
            where = f"[{section}]" if section else "the top level"
            raise bad_value(source, dotted, f"missing key {f.key!r} in {where}", f.allowed())
        out[si_name(f.key)] = val
    return out
