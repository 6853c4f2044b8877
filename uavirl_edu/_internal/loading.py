"""Checked reading of the package's files (trajectories and learner models).

:class:`FileCheck` turns every defect of a file into a ``ValueError`` that names the file and
the field: the path (a ``str`` or an ``os.PathLike``, else a ``ValueError`` naming
``path``; a missing file stays ``FileNotFoundError``, a directory is an
``IsADirectoryError``), a size bound checked before anything is allocated, pickle-free
``.npz`` reading with every array header checked against the bytes that hold it, and the
dtype, shape, finiteness and range of each field. :func:`digest` is the SHA-256 checksum of a
file's fields; :func:`plain_params` and :func:`check_params` store and validate an
estimator's parameters.
"""

from __future__ import annotations

import hashlib
import json
import lzma
import math
import os
import stat
import struct
import zipfile
import zlib
from collections.abc import Callable, Iterable, Mapping, Sequence
from pathlib import Path
from typing import Any, TypeVar

import numpy as np
from numpy.typing import DTypeLike, NDArray

__all__ = ["MAX_FILE_BYTES", "FileError", "FileCheck", "digest", "check_params", "plain_params",
           "short_repr", "file_path"]

MAX_FILE_BYTES = 1 << 30
"""Largest file a loader reads, and largest total size of the arrays inside it (1 GiB)."""

_ARCHIVE_ERRORS = (OSError, EOFError, ValueError, KeyError, IndexError, TypeError,
                   OverflowError, NotImplementedError, RuntimeError, struct.error, zlib.error,
                   lzma.LZMAError, zipfile.BadZipFile)
"""What the zip and ``.npy`` readers raise on damaged bytes (RuntimeError: an 'encrypted'
flag, NotImplementedError: an unknown compression method, struct.error: a short header)."""

_KIND_NAMES = {"f": "floating-point numbers", "i": "integers", "b": "booleans", "U": "text"}

E = TypeVar("E")


class FileError(ValueError):
    """A file that is not what its loader reads: the message names the file and the field."""


class FileCheck:
    """The checks of one file ``path`` holding a ``what`` (e.g. ``"trajectories"``).

    Every method raises ``ValueError("'<path>' is not a valid <what> file: field '<name>'
    ...")`` on a bad field; :meth:`error` builds such an error for checks of the caller's own.
    """

    def __init__(self, path: str | os.PathLike, what: str) -> None:
        self.path = file_path(path)
        self.what = what

    def error(self, reason: str, field: str | None = None) -> FileError:
        """A :class:`FileError` naming the file, the ``field`` (if any) and the ``reason``."""
        where = "" if field is None else f"field {field!r} "
        return FileError(f"{str(self.path)!r} is not a valid {self.what} file: {where}{reason}")

    # -- the file itself ---------------------------------------------------------------------
    def existing_file(self) -> Path:
        """The path, checked to be a regular file of at most :data:`MAX_FILE_BYTES`.

        ``FileNotFoundError`` if nothing is there, ``IsADirectoryError`` for a directory,
        ``ValueError`` for another kind of file (a FIFO, a device) or a file too large."""
        try:
            info = self.path.stat()
        except FileNotFoundError:
            raise FileNotFoundError(f"{self.what} file {str(self.path)!r} does not exist"
                                    ) from None
        except OSError as error:
            raise self.error(f"cannot be read ({type(error).__name__}: {error})") from error
        if stat.S_ISDIR(info.st_mode):
            raise IsADirectoryError(f"{str(self.path)!r} is a directory, not a {self.what} file")
        if not stat.S_ISREG(info.st_mode):
            raise self.error("it is not a regular file")
        if info.st_size > MAX_FILE_BYTES:
            raise self.error(f"it has {info.st_size} bytes, more than the {MAX_FILE_BYTES} "
                             "bytes a file of this package may have")
        return self.path

    def archive(self) -> None:
        """Check the file is a zip archive whose members' sizes add up to at most
        :data:`MAX_FILE_BYTES` (checked before any is decompressed) and whose CRC-32
        checksums hold."""
        try:
            with zipfile.ZipFile(self.path) as archive:
                members = archive.infolist()
                declared = sum(member.file_size for member in members)
                if declared > MAX_FILE_BYTES:
                    raise self.error(f"its members declare {declared} bytes, more than "
                                     f"{MAX_FILE_BYTES}")
                names = [member.filename for member in members]
                if len(set(names)) != len(names):
                    raise self.error("it is truncated or corrupted (duplicate archive members)")
                damaged = archive.testzip()
        except FileError:
            raise
        except _ARCHIVE_ERRORS as error:
            raise self.corrupted(error) from error
        if damaged is not None:
            raise self.corrupted(zipfile.BadZipFile(f"bad CRC-32 for {damaged}"))

    def corrupted(self, error: BaseException) -> FileError:
        """The error of a file whose bytes the readers cannot parse."""
        return self.error(f"it is truncated or corrupted ({type(error).__name__}: {error})")

    def npz(self) -> dict[str, NDArray[Any]]:
        """Every array of an ``.npz`` file, read without pickle, by name.

        Checks :meth:`existing_file` and :meth:`archive`, then each member's ``.npy`` header
        before reading its data: no Python objects, and exactly as many bytes declared as the
        member holds (a header claiming 10^12 rows is refused before anything is allocated)."""
        self.existing_file()
        self.archive()
        arrays: dict[str, NDArray[Any]] = {}
        try:
            with zipfile.ZipFile(self.path) as archive:
                for member in archive.infolist():
                    name = member.filename.removesuffix(".npy")
                    if not member.filename.endswith(".npy") or name in arrays:
                        raise self.error(f"member {member.filename!r} is not an .npy array")
                    with archive.open(member) as handle:
                        self._check_header(name, handle, member.file_size)
                    with archive.open(member) as handle:
                        arrays[name] = np.lib.format.read_array(handle, allow_pickle=False)
        except FileError:
            raise
        except _ARCHIVE_ERRORS as error:
            raise self.corrupted(error) from error
        return arrays

    def _check_header(self, name: str, handle: Any, member_size: int) -> None:
        version = np.lib.format.read_magic(handle)
        if version == (1, 0):
            shape, _, dtype = np.lib.format.read_array_header_1_0(handle)
        elif version == (2, 0):
            shape, _, dtype = np.lib.format.read_array_header_2_0(handle)
        else:
            raise self.error(f"is stored in .npy format version {version}, expected (1, 0) or "
                             "(2, 0)", name)
        if dtype.hasobject:
            raise self.error("holds Python objects, which are only stored with pickle "
                             "(refused)", name)
        count = math.prod(shape)
        data_bytes = member_size - handle.tell()
        if count and dtype.itemsize == 0:
            raise self.error(f"has the empty dtype {dtype} with shape {shape}", name)
        if count * dtype.itemsize != data_bytes:
            raise self.error(f"declares shape {shape} of {dtype} ({count * dtype.itemsize} "
                             f"bytes), but its data has {data_bytes} bytes: the file is "
                             "truncated or corrupted", name)

    # -- fields ------------------------------------------------------------------------------
    def members(self, present: Iterable[object], required: Iterable[str],
                optional: Iterable[str] = (), *, noun: str = "arrays",
                field: str | None = None) -> None:
        """Check that every ``required`` name is ``present`` and nothing else is (besides
        ``optional`` names); ``noun`` names what they are in the message (``"arrays"``,
        ``"parameters"``), ``field`` the field holding them (None: the file)."""
        present, required = list(present), list(required)
        missing = [name for name in required if name not in present]
        if missing:
            raise self.error(f"missing {noun} {missing}", field)
        allowed = set(required) | set(optional)
        extra = sorted(name if isinstance(name, str) else short_repr(name)
                       for name in present if name not in allowed)
        if extra:
            raise self.error(f"unexpected {noun} {extra[:5]}: expected only {sorted(allowed)}",
                             field)

    def array(self, name: str, value: object, dtype: DTypeLike,
              shape: Sequence[int | None] | None = None, *, finite: bool = True,
              nan: bool = False, low: float | None = None, high: float | None = None
              ) -> NDArray[Any]:
        """``value`` as an array of ``dtype``, checked.

        ``value`` must be an ndarray whose dtype is of ``dtype``'s kind and casts to it
        safely (so int32 is accepted for int64, uint64 and bool are not); ``shape`` gives the
        expected shape, None for any length of that axis (None: any shape). Floats must be
        finite when ``finite`` (``nan=True`` accepts NaN but not infinity); every value must
        lie in ``[low, high]`` where given (NaN aside). Returns a copy as ``dtype``."""
        target = np.dtype(dtype)
        if not isinstance(value, np.ndarray):
            raise self.error(f"is a {type(value).__name__}, expected an array of "
                             f"{_KIND_NAMES.get(target.kind, target)}", name)
        kinds = "iu" if target.kind == "i" else target.kind
        if value.dtype.kind not in kinds or (target.kind != "U" and not np.can_cast(
                value.dtype, target, "safe")):
            raise self.error(f"has dtype {value.dtype}, expected "
                             f"{_KIND_NAMES.get(target.kind, target)} ({target})", name)
        if shape is not None and (value.ndim != len(shape) or any(
                want is not None and have != want for have, want in zip(value.shape, shape))):
            wanted = "(" + ", ".join("n" if s is None else str(s) for s in shape) + (
                ",)" if len(shape) == 1 else ")")
            raise self.error(f"has shape {value.shape}, expected {wanted}", name)
        out = value.copy() if target.kind == "U" else value.astype(target)
        if target.kind == "f" and finite:
            bad = ~np.isfinite(out)
            if nan:
                bad &= ~np.isnan(out)
            if bad.any():
                where = tuple(int(i) for i in np.argwhere(bad)[0])
                raise self.error(f"holds {out[where].item()!r} at {where}, expected finite numbers"
                                 + (" (or NaN)" if nan else ""), name)
        for bound, outside, word in ((low, np.less, ">="), (high, np.greater, "<=")):
            if bound is not None and out.size:
                bad = outside(out, bound)
                if bad.any():
                    where = tuple(int(i) for i in np.argwhere(bad)[0])
                    raise self.error(f"holds {out[where].item()!r} at {where}, expected values "
                                     f"{word} {bound}", name)
        return out

    def integer(self, name: str, value: object, *, low: int | None = None,
                high: int | None = None) -> int:
        """``value`` (a Python or NumPy integer, or a 0-d integer array; not a bool) as an
        ``int`` in ``[low, high]`` where given."""
        if isinstance(value, np.ndarray) and value.shape == () and value.dtype.kind in "iu":
            value = value.item()
        if isinstance(value, (bool, np.bool_)) or not isinstance(value, (int, np.integer)):
            raise self.error(f"= {short_repr(value)} is invalid: expected an integer", name)
        number = int(value)
        if (low is not None and number < low) or (high is not None and number > high):
            span = f"{'-inf' if low is None else low}..{'inf' if high is None else high}"
            raise self.error(f"= {number} is invalid: expected an integer in {span}", name)
        return number

    def text(self, name: str, value: object) -> str:
        """``value`` (a ``str`` or a 0-d text array) as a ``str``."""
        if isinstance(value, np.ndarray) and value.shape == () and value.dtype.kind == "U":
            value = str(value)
        if not isinstance(value, str):
            raise self.error(f"= {short_repr(value)} is invalid: expected a text", name)
        return value

    def json(self, name: str, value: object) -> Any:
        """The JSON document held by the text field ``name``."""
        text = self.text(name, value)
        try:
            return json.loads(text)
        except (ValueError, RecursionError) as error:
            raise self.error(f"is not valid JSON ({error})", name) from error

    def checksum(self, fields: Mapping[str, Any], name: str = "sha256") -> None:
        """Check the stored SHA-256 ``fields[name]`` against :func:`digest` of ``fields``."""
        stored = self.text(name, fields[name])
        try:
            computed = digest(fields, exclude=name)
        except RecursionError:
            deep = next((key for key in sorted(fields, key=str)
                         if key != name and _too_deep(fields[key])), None)
            raise self.error("holds values nested too deeply to read",
                             None if deep is None else str(deep)) from None
        if stored != computed:
            raise self.error("checksum mismatch: the file was damaged or edited after it was "
                             "written", name)


def file_path(path: object, name: str = "path") -> Path:
    """``path`` (a ``str`` or an ``os.PathLike``) as a ``Path``; ``ValueError`` naming the
    parameter ``name`` for anything else (None, a number, bytes)."""
    if not isinstance(path, (str, os.PathLike)):
        raise ValueError(f"{name} = {short_repr(path)} is invalid: expected a file path (a str "
                         "or an os.PathLike)")
    try:
        return Path(path)
    except TypeError as error:  # an os.PathLike whose __fspath__ returns bytes
        raise ValueError(f"{name} = {short_repr(path)} is invalid: expected a file path (a str "
                         f"or an os.PathLike) ({error})") from None


def short_repr(value: object, limit: int = 80) -> str:
    """``repr(value)``, cut to ``limit`` characters; a value whose ``repr`` fails (nested
    too deeply, or raising) is shown by its type."""
    try:
        text = repr(value)
    except RecursionError:
        return f"<a {type(value).__name__} nested too deeply to show>"
    except Exception as error:  # a repr that raises
        return f"<a {type(value).__name__} whose repr raises {type(error).__name__}>"
    return text if len(text) <= limit else text[:limit] + "..."


def digest(fields: Mapping[str, Any], exclude: str = "sha256") -> str:
    """SHA-256 (hex) of a file's fields but ``exclude``, in the order of their names.

    Each name is hashed, then the value: an ndarray by its bytes, a mapping whose values are
    all ndarrays by each (name, bytes) in the order of the names, anything else by its
    ``repr``. Dtypes and shapes are not hashed: the loaders check them field by field."""
    h = hashlib.sha256()
    for key in sorted((k for k in fields if k != exclude), key=str):
        value = fields[key]
        h.update(str(key).encode())
        if isinstance(value, np.ndarray):
            h.update(value.tobytes())
        elif isinstance(value, Mapping) and all(isinstance(v, np.ndarray)
                                                for v in value.values()):
            for name in sorted(value, key=str):
                h.update(str(name).encode())
                h.update(value[name].tobytes())
        else:
            h.update(repr(value).encode())
    return h.hexdigest()


def plain_params(params: Mapping[str, Any]) -> dict[str, Any]:
    """An estimator's parameters as a file stores them: NumPy scalars as Python numbers,
    ``random_state`` as an ``int`` or None (a Generator is not stored)."""
    plain = {key: value.item() if isinstance(value, np.generic) else value
             for key, value in params.items()}
    seed = plain.get("random_state")
    if not isinstance(seed, int) or isinstance(seed, bool):
        plain["random_state"] = None
    return plain


def check_params(check: FileCheck, estimator: Callable[..., E], params: object,
                 validate: Callable[[E], None], name: str = "params") -> E:
    """``estimator(**params)``, validated by ``validate`` (the estimator's own check).

    ``params`` must be a dict with exactly the estimator's parameter names; a value may be a
    bool only where the default is one; ``random_state`` is an integer or None. Any failure
    is a ``ValueError`` naming the file and the field ``name``."""
    defaults = estimator().get_params()  # type: ignore[attr-defined]
    if not isinstance(params, dict):
        raise check.error(f"is a {type(params).__name__}, expected a dict of the parameters",
                          name)
    check.members(params, defaults, noun="parameters", field=name)
    for key, value in params.items():
        flag = isinstance(defaults[key], bool)
        if isinstance(value, (bool, np.bool_)) != flag or not _is_plain(value):
            allowed = "True or False" if flag else "None, a number, a text or a tuple of them"
            raise check.error(f"holds {key} = {short_repr(value)}: expected {allowed}", name)
    seed = params["random_state"]
    if seed is not None and (isinstance(seed, bool) or not isinstance(seed, int)):
        raise check.error(f"holds random_state = {short_repr(seed)}: expected an integer or None",
                          name)
    try:
        model = estimator(**params)
        validate(model)
    except (ValueError, TypeError) as error:
        raise check.error(f"holds an invalid parameter: {error}", name) from error
    return model


def _too_deep(value: object) -> bool:
    """Whether ``repr(value)`` exceeds the recursion limit (a structure nested too deeply)."""
    try:
        repr(value)
    except RecursionError:
        return True
    return False


def _is_plain(value: object) -> bool:
    """Whether ``value`` is None, a bool, an int, a float, a str, or a tuple or list of them."""
    if isinstance(value, (tuple, list)):
        return all(_is_plain(item) and not isinstance(item, (tuple, list)) for item in value)
    return value is None or type(value) in (bool, int, float, str)
