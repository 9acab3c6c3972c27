"""MATLAB ``.mat`` files: any file holding a data variable, and the CWRU and MFPT data sets.

Files of MATLAB v4 to v7 are read with :func:`scipy.io.loadmat`; v7.3 files are
HDF5 files and are read with h5py. Both come out in one form: numeric arrays
in MATLAB's orientation with singleton axes squeezed, text as ``str``, structs
as dicts of their fields.
"""

from __future__ import annotations

import logging
import math
import re
import struct
import zlib
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import h5py
import numpy as np
import scipy.io

from .._validation import check_fs, invalid, memory_shortfall
from ..bearing import BearingGeometry, OperatingCondition, get_bearing
from ..exceptions import CmtoolError, InvalidParameterError, RecordingError
from ..recording import FINITE_CHECK_BLOCK, Channel, Recording
from ._files import (
    check_memory,
    convert_hint,
    input_file,
    locked_error,
    name_text,
    option_text,
)
from ._hdf5 import is_hdf5
from ._hdf5_links import link_problem, virtual_problem

__all__ = [
    "MatVariable",
    "is_cwru_mat",
    "is_mat",
    "is_mat73",
    "is_mfpt_mat",
    "mat_variables",
    "read_cwru_mat",
    "read_mat",
    "read_mfpt_mat",
]

logger = logging.getLogger(__name__)

_CWRU_VAR = re.compile(r"^X(\d+)_(DE|FE|BA)_time$")
_CWRU_LOCATIONS = {"DE": "drive end", "FE": "fan end", "BA": "base"}
_LBF = 4.4482216152605  # N per pound-force
# The two sample rates of the CWRU Bearing Data Center [Hz]: its drive-end records were taken
# at 12 kHz and at 48 kHz, its fan-end records at 12 kHz.
_CWRU_RATES = (12000.0, 48000.0)
# Normal-baseline records of the CWRU set are 48 kHz, though often read as 12 kHz.
_CWRU_48K_BASELINES = {97, 98, 99, 100}

_HEADER_V5 = b"MATLAB 5.0 MAT-file"  # v5, v6 and v7 files
_HEADER_V73 = b"MATLAB 7.3 MAT-file"  # the HDF5 user block MATLAB writes
_NUMERIC = {"double", "single", "int8", "uint8", "int16", "uint16", "int32", "uint32",
            "int64", "uint64"}
# names of a scalar variable that holds the sample rate, compared in lower case
# without underscores (UESTC files store "SampleFrequency")
_FS_NAMES = {"fs", "samplefrequency", "samplingfrequency", "samplerate", "samplingrate"}
# bytes per declared value that reading a variable into a recording holds at once: the
# array read (at most 8 bytes a value), its float64 copy, the stacked channels and the
# recording's read-only copy
_READ_BYTES = 4 * 8


@dataclass(frozen=True, slots=True)
class MatVariable:
    """One variable of a .mat file, as listed without reading its values.

    Attributes
    ----------
    name : str
    shape : tuple of int
        MATLAB's shape (rows, columns, ...).
    kind : {'numeric', 'text', 'logical', 'struct', 'cell', 'other'}
    """

    name: str
    shape: tuple[int, ...]
    kind: str

    @property
    def size(self) -> int:
        """Number of elements."""
        return math.prod(self.shape)

    def describe(self) -> str:
        """``name (rows x cols kind)``, for messages."""
        dims = "x".join(map(str, self.shape))  # none for a v7.3 struct or scalar dataset
        return f"{self.name} ({dims} {self.kind})" if dims else f"{self.name} ({self.kind})"


def _header(path: Path) -> bytes:
    with open(path, "rb") as fh:
        return fh.read(len(_HEADER_V73))


def is_mat73(path: str | Path) -> bool:
    """Return True if ``path`` is a MATLAB v7.3 file (HDF5 with MATLAB's header)."""
    try:
        return _header(Path(path)) == _HEADER_V73
    except OSError:
        return False


def _is_v4(path: Path) -> bool:
    """Whether a .mat file starts like a MATLAB v4 matrix (v4 files have no header).

    The first 20 bytes are the matrix's int32 fields type (MOPT digits), rows,
    columns, imaginary flag and name length, in either byte order.
    """
    if path.suffix.lower() != ".mat":
        return False
    with open(path, "rb") as fh:
        head = fh.read(20)
    if len(head) < 20:
        return False
    for machine, order in enumerate("<>"):  # M is 0 little-endian, 1 big-endian
        mopt, rows, cols, imag, namlen = struct.unpack(f"{order}5i", head)
        m, o, p, t = mopt // 1000, mopt // 100 % 10, mopt // 10 % 10, mopt % 10
        if (0 <= mopt and m == machine and o == 0 and p <= 5 and t <= 2 and rows >= 0
                and cols >= 0 and imag in (0, 1) and 0 < namlen <= 64):
            return True
    return False


def _read_as_v5(path: Path) -> bool:
    """Whether scipy reads ``path`` as a v5 file, as its ``_get_matfile_version`` decides.

    Not by MATLAB's header text: that is free text, and a file another writer
    labelled otherwise is read as v5 all the same, by its version bytes 124-127
    (damaged, it crashed the interpreter past :func:`_check_v5`).
    """
    with open(path, "rb") as fh:
        head = fh.read(128)
    if len(head) < 20 or 0 in head[:4]:  # scipy: too short, or a v4 file
        return False
    version = head[124:128]
    if len(version) < 4:
        return True  # scipy fails to read it; _check_v5 says it is cut short
    major = version[1] if version[2] == ord("I") else version[0]
    return major == 1


def is_mat(path: str | Path) -> bool:
    """Return True if ``path`` is a MATLAB file (v5-v7.3 by the header, v4 by its first matrix)."""
    path = Path(path)
    try:
        return _header(path) in (_HEADER_V5, _HEADER_V73) or _is_v4(path)
    except OSError:
        return False


# MAT-file v5 data types (MATLAB's "MAT-File Format", table 1-1) and their item sizes
_MI_SIZES = {1: 1, 2: 1, 3: 2, 4: 2, 5: 4, 6: 4, 7: 4, 9: 8, 12: 8, 13: 8, 16: 1, 17: 2, 18: 4}
_MI_MATRIX, _MI_COMPRESSED = 14, 15
_MAX_DEPTH = 32  # nesting of structs and cells that a file may use


def _check_v5(path: Path) -> None:
    """Walk the data elements of a v5 file; raise on a type or size that cannot be.

    scipy's reader trusts these fields: an unknown type or a size past the end
    of the file crashes the interpreter (SIGSEGV, SIGBUS) instead of raising.
    The walk reads the file once; compressed elements are inflated as a stream
    (:func:`_check_compressed`), a numeric array's values passed over without
    being kept.
    """
    raw = path.read_bytes()
    if len(raw) < 128:
        raise RecordingError(f"{path.name} is not a readable MATLAB .mat file (the header "
                             "is cut short).")
    order = {b"IM": "<", b"MI": ">"}.get(raw[126:128])
    if order is None:
        raise RecordingError(f"{path.name} is not a readable MATLAB .mat file (no endian "
                             "indicator).")
    _walk_v5(raw, 128, len(raw), order, path, 0, top=True)


def _elements(raw: bytes, start: int, end: int, order: str, small: bool
              ) -> list[tuple[int, int, int, int]]:
    """Return ``(type, data offset, size, tag offset)`` of each data element in a span."""
    out = []
    offset = start
    while offset < end:
        if end - offset < 8:
            raise _BadMat("a cut data element", offset)
        kind, size = struct.unpack_from(order + "II", raw, offset)
        if small and kind >> 16:  # a small element: size and type in one word, 4 bytes data
            size, kind = kind >> 16, kind & 0xFFFF
            if size > 4:
                raise _BadMat(f"a small element of {size} bytes", offset)
            out.append((kind, offset + 4, size, offset))
            offset += 8
            continue
        if offset + 8 + size > end:
            raise _BadMat(f"an element of {size} bytes that runs past its end", offset)
        out.append((kind, offset + 8, size, offset))
        # elements are padded to 8 bytes, except compressed ones
        offset += 8 + size + (0 if kind == _MI_COMPRESSED else -size % 8)
    return out


class _BadMat(Exception):
    def __init__(self, what: str, offset: int) -> None:
        super().__init__(f"{what} at byte {offset}")


def _walk_v5(raw: bytes, start: int, end: int, order: str, path: Path, depth: int,
             top: bool = False) -> None:
    try:
        for kind, body, size, offset in _elements(raw, start, end, order, small=False):
            if kind == _MI_COMPRESSED:
                _check_compressed(_Inflated(raw, body, body + size, offset), order, path,
                                  depth + 1)
            elif kind == _MI_MATRIX:
                _check_matrix(raw, body, body + size, order, path, depth + 1)
            else:
                raise _BadMat(f"a top-level element of type {kind}", offset)
    except _BadMat as exc:
        raise RecordingError(f"{path.name} is not a readable MATLAB .mat file ({exc}).") \
            from None


class _Inflated:
    """The inflated bytes of one compressed element, read forward in bounded pieces.

    A zlib stream of zeros inflates a thousandfold: the whole may not fit in
    memory, so only what is asked for is inflated (``max_length``).
    """

    _PIECE = 1 << 20

    def __init__(self, raw: bytes, start: int, end: int, offset: int) -> None:
        self._inflate = zlib.decompressobj()
        self._tail = raw[start:end]
        self._offset = offset  # of the compressed element, for messages
        self._ahead = b""  # a byte read by at_end()
        self.pos = 0  # inflated bytes consumed

    def _next(self, n: int) -> bytes:
        if self._ahead:
            out, self._ahead = self._ahead, b""
            return out
        try:
            out = self._inflate.decompress(self._tail, n)
        except zlib.error as exc:
            raise _BadMat(f"compressed data that does not inflate ({exc})",
                          self._offset) from None
        self._tail = self._inflate.unconsumed_tail
        return out

    def read(self, n: int) -> bytes:
        """Return the next ``n`` bytes (fewer at the end)."""
        out = bytearray()
        while len(out) < n:
            piece = self._next(min(n - len(out), self._PIECE))
            if not piece:
                break
            out += piece
        self.pos += len(out)
        return bytes(out)

    def skip(self, n: int) -> int:
        """Pass over the next ``n`` bytes without keeping them; return how many there were."""
        left = n
        while left:
            piece = self._next(min(left, self._PIECE))
            if not piece:
                break
            left -= len(piece)
        self.pos += n - left
        return n - left

    def at_end(self) -> bool:
        """Whether every byte has been read; raise if the stream is cut short."""
        if not self._ahead:
            self._ahead = self._next(1)
        if self._ahead:
            return False
        if not self._inflate.eof:
            raise _BadMat("compressed data that does not inflate (the stream is cut short)",
                          self._offset)
        return True


# bytes that the flags, dimensions or name of an array may take: 1024 dimensions or a
# 4096-character name, far beyond what MATLAB writes (63-character names)
_MAX_ARRAY_HEADER = 1 << 12


def _check_compressed(stream: _Inflated, order: str, path: Path, depth: int) -> None:
    """Check the arrays of a compressed element, inflating it piece by piece.

    A cell, struct or object is inflated whole (its size checked against the
    memory first) and checked as an uncompressed one. Of a numeric or char
    array only the flags, dimensions, name and the tags of its data are kept;
    its values are passed over, or, when it declares more values than can be
    read into memory, not inflated at all: reading it is refused then, by name
    (:func:`_read_values`), and nothing reads it.
    """
    while not stream.at_end():
        at = stream.pos
        tag = stream.read(8)
        if len(tag) < 8:
            raise _BadMat("a cut data element", at)
        kind, size = struct.unpack(order + "II", tag)
        if kind != _MI_MATRIX:
            raise _BadMat(f"a top-level element of type {kind}", at)
        if not _check_matrix_stream(stream, tag, at, at + 8 + size, order, path, depth):
            return


def _check_matrix_stream(stream: _Inflated, tag: bytes, at: int, end: int, order: str,
                         path: Path, depth: int) -> bool:
    """:func:`_check_matrix` of the array at ``at`` in ``stream``; False if not read to its end.

    Offsets are inflated bytes; ``head`` holds the array from its tag (at ``at``).
    """
    if depth > _MAX_DEPTH:
        raise _BadMat(f"structs or cells nested deeper than {_MAX_DEPTH} levels", at + 8)
    head = bytearray(tag)
    parts: list[tuple[int, int, int, int]] = []
    while stream.pos < end and len(parts) < 3:  # flags, dimensions, name
        parts.append(_stream_element(stream, head, at, end, order, keep=True))
    flags = parts[0] if parts and parts[0][:3:2] == (6, 8) else None
    mclass = None if flags is None else \
        struct.unpack_from(order + "I", head, flags[1] - at)[0] & 0xFF
    if mclass is None or mclass in (1, 2, 3) or stream.pos >= end:
        # a cell, struct or object (or a damaged header): inflated whole, checked as usual
        check_memory(end - at, f"{path.name}: a compressed array of {end - at} bytes")
        head += stream.read(end - stream.pos)
        _check_matrix(bytes(head), 8, len(head), order, path, depth)
        return True
    if len(parts) == 3 and parts[1][0] == 5 and parts[1][2] % 4 == 0:
        dims = struct.unpack_from(f"{order}{parts[1][2] // 4}i", head, parts[1][1] - at)
        if min(dims, default=0) >= 0 and \
                memory_shortfall(_READ_BYTES * math.prod(dims)) is not None:
            return False  # too big to read: refused when read, so not inflated here
    while stream.pos < end:  # the values: their tags kept, the values passed over
        parts.append(_stream_element(stream, head, at, end, order, keep=False))
    _check_parts(head, parts, at + 8, order, path, depth, base=at)
    return True


def _stream_element(stream: _Inflated, head: bytearray, at: int, end: int, order: str,
                    keep: bool) -> tuple[int, int, int, int]:
    """Read one sub-element of an array from ``stream``, as :func:`_elements` does.

    Its tag is appended to ``head`` (which starts at ``at``), and its body too
    with ``keep``.
    """
    offset = stream.pos
    if end - offset < 8:
        raise _BadMat("a cut data element", offset)
    tag = stream.read(8)
    if len(tag) < 8:
        raise _BadMat("a cut data element", offset)
    kind, size = struct.unpack(order + "II", tag)
    if kind >> 16:  # a small element: size and type in one word, 4 bytes data
        if keep:
            head += tag
        size, kind = kind >> 16, kind & 0xFFFF
        if size > 4:
            raise _BadMat(f"a small element of {size} bytes", offset)
        return kind, offset + 4, size, offset
    if offset + 8 + size > end:
        raise _BadMat(f"an element of {size} bytes that runs past its end", offset)
    padded = min(size + -size % 8, end - offset - 8)  # padded to 8 bytes within the array
    if keep:
        if size > _MAX_ARRAY_HEADER:
            raise _BadMat(f"an array header element of {size} bytes", offset)
        head += tag
        body = stream.read(padded)
        head += body
        got = len(body)
    else:
        got = stream.skip(padded)
    if got < padded:
        raise _BadMat(f"an element of {size} bytes that runs past its end", offset)
    return kind, offset + 8, size, offset


def _check_matrix(raw: bytes, start: int, end: int, order: str, path: Path,
                  depth: int) -> None:
    """Check one miMATRIX element: flags, dimensions, name, then what its class holds."""
    if depth > _MAX_DEPTH:
        raise _BadMat(f"structs or cells nested deeper than {_MAX_DEPTH} levels", start)
    if start == end:
        return  # an empty array inside a cell or struct
    _check_parts(raw, _elements(raw, start, end, order, small=True), start, order, path, depth)


def _check_parts(raw: bytes | bytearray, parts: list[tuple[int, int, int, int]], start: int,
                 order: str, path: Path, depth: int, base: int = 0) -> None:
    """Check the sub-elements of the array at ``start``; ``raw[0]`` is at offset ``base``.

    ``raw`` holds at least the bodies read here: flags and dimensions, and for
    a cell, struct or object (``base`` 0 then) every element.
    """
    if len(parts) < 3 or parts[0][:3:2] != (6, 8) or parts[1][0] != 5 or parts[1][2] < 8:
        raise _BadMat("an array without its flags, dimensions and name", start)
    for kind, _, size, offset in parts:
        if kind != _MI_MATRIX and (kind not in _MI_SIZES or size % _MI_SIZES[kind]):
            raise _BadMat(f"{size} bytes of type {kind}", offset)
    flags = struct.unpack_from(order + "I", raw, parts[0][1] - base)[0]
    mclass, complex_ = flags & 0xFF, bool(flags & 0x800)
    dims = struct.unpack_from(f"{order}{parts[1][2] // 4}i", raw, parts[1][1] - base)
    if min(dims) < 0:
        raise _BadMat(f"negative dimensions {dims}", parts[1][3])
    count = math.prod(dims)
    rest = parts[3:]
    if mclass == 4 or 6 <= mclass <= 15:  # char and numeric: real part, imaginary part
        if len(rest) != 1 + complex_ or any(k == _MI_MATRIX for k, *_ in rest):
            raise _BadMat(f"an array of class {mclass} with {len(rest)} data parts", start)
        for kind, _, size, offset in rest:
            if kind in (16, 17, 18) and mclass == 4:
                continue  # UTF-8/16 text: a character may take several code units
            if size != count * _MI_SIZES[kind]:
                raise _BadMat(f"{size} bytes for {count} values of type {kind}", offset)
    elif mclass == 1:  # cell: one array per element
        if len(rest) != count or any(k != _MI_MATRIX for k, *_ in rest):
            raise _BadMat(f"a cell of {count} elements with {len(rest)} arrays", start)
        for _, body, size, _ in rest:
            _check_matrix(raw, body, body + size, order, path, depth + 1)
    elif mclass in (2, 3):  # struct, object: name length, names, one array per field
        if mclass == 3:
            rest = rest[1:]  # the class name
        if len(rest) < 2 or rest[0][2] != 4:
            raise _BadMat("a struct without its field names", start)
        length = struct.unpack_from(order + "i", raw, rest[0][1])[0]
        n_fields = rest[1][2] // length if length > 0 else 0
        arrays = rest[2:]
        if length <= 0 or rest[1][2] % length or len(arrays) != n_fields * count \
                or any(k != _MI_MATRIX for k, *_ in arrays):
            raise _BadMat("a struct whose fields do not match their names", start)
        for _, body, size, _ in arrays:
            _check_matrix(raw, body, body + size, order, path, depth + 1)
    # sparse (5) and the rest are left to scipy, which refuses them or reads them


def _kind_v5(mclass: str) -> str:
    if mclass in _NUMERIC:
        return "numeric"
    return {"char": "text", "logical": "logical", "struct": "struct",
            "cell": "cell"}.get(mclass, "other")


def _kind_v73(obj: h5py.Dataset | h5py.Group) -> str:
    mclass = obj.attrs.get("MATLAB_class", b"")
    mclass = mclass.decode() if isinstance(mclass, bytes) else str(mclass)
    if isinstance(obj, h5py.Group):
        return "struct" if mclass == "struct" else "other"
    if obj.dtype.kind == "O" or mclass == "cell":
        return "cell"
    if mclass in _NUMERIC or (not mclass and obj.dtype.kind in "fiu"):
        return "numeric"
    return _kind_v5(mclass)


def _not_mat(path: Path, exc: BaseException) -> RecordingError:
    return RecordingError(f"{path.name} is not a readable MATLAB .mat file "
                          f"({type(exc).__name__}: {exc}).")


def mat_variables(path: str | Path) -> list[MatVariable]:
    """List the variables of a .mat file (any version) without reading their values.

    Raises
    ------
    RecordingError
        If the file is missing, unreadable, or not a .mat file.
    """
    path = input_file(path)
    try:
        if is_mat73(path):
            with h5py.File(path, "r") as f:
                out = []
                for name, obj in f.items():
                    if name.startswith("#"):  # MATLAB's hidden groups (#refs#, #subsystem#)
                        continue
                    # h5py lists a link to a missing file as None; a virtual dataset's
                    # missing source would be read as zeros
                    problem = (link_problem(f, name, path) if obj is None else
                               virtual_problem(obj, path) if isinstance(obj, h5py.Dataset)
                               else None)
                    if problem is not None:
                        raise RecordingError(f"{path.name}: variable {name!r} {problem}.")
                    shape = () if isinstance(obj, h5py.Group) else tuple(obj.shape[::-1])
                    if "MATLAB_empty" in obj.attrs:
                        shape = (0, 0)
                    out.append(MatVariable(name, shape, _kind_v73(obj)))
                return out
        if _read_as_v5(path):  # v4 files have no header and other elements
            _check_v5(path)
        return [MatVariable(name, tuple(shape), _kind_v5(mclass))
                for name, shape, mclass in scipy.io.whosmat(path)]
    except RecordingError:
        raise
    except Exception as exc:  # scipy and h5py raise many kinds on a corrupt file
        # scipy reads an HDF5 file without MATLAB's header as a v4 or v5 one: NotImplementedError,
        # or "Unknown mat file type, version 0, 0" (one that h5py wrote, say)
        if isinstance(exc, NotImplementedError) or is_hdf5(path):
            raise RecordingError(f"{path.name}: a MATLAB v7.3 file without MATLAB's header "
                                 "(an HDF5 file); save it again with MATLAB or "
                                 "hdf5storage.") from None
        raise locked_error(path, exc) or _not_mat(path, exc) from None


def _decode_v73(obj: h5py.Dataset | h5py.Group, kind: str, where: str) -> Any:
    if kind == "struct":
        return {k: _decode_v73(v, _kind_v73(v), f"{where}.{k}") for k, v in obj.items()}
    if kind in ("cell", "other"):
        return None
    if "MATLAB_empty" in obj.attrs:
        return np.zeros((0,))
    # a chunked dataset holding only its fill value declares any shape in a few bytes
    check_memory(_READ_BYTES * obj.size, f"{where} ({'x'.join(map(str, obj.shape[::-1]))})")
    value = obj[()]
    if value.dtype.names and {"real", "imag"} <= set(value.dtype.names):
        value = value["real"] + 1j * value["imag"]
    value = np.asarray(value).T  # HDF5 stores MATLAB's column-major arrays transposed
    if kind == "text":
        rows = np.atleast_2d(value)
        text = ["".join(map(chr, row)) for row in rows.astype(np.uint32)]
        return text[0] if len(text) == 1 else text
    value = np.squeeze(value)
    return value.astype(bool) if kind == "logical" else value


def _read_values(path: Path, variables: Sequence[MatVariable]) -> dict[str, Any]:
    """Read the variables in the common form (see the module docstring).

    A variable whose declared size cannot be read into memory is refused first
    (:func:`check_memory`), before scipy or h5py allocate it.
    """
    for var in variables:
        check_memory(_READ_BYTES * var.size, f"{path.name}: variable {var.describe()}")
    names = [v.name for v in variables]
    try:
        if is_mat73(path):
            with h5py.File(path, "r") as f:
                return {n: _decode_v73(f[n], _kind_v73(f[n]), f"{path.name}: variable {n!r}")
                        for n in names}
        content = scipy.io.loadmat(path, variable_names=list(names), simplify_cells=True)
    except RecordingError:
        raise
    except Exception as exc:  # as in mat_variables
        raise locked_error(path, exc) or _not_mat(path, exc) from None
    return {n: content[n] for n in names if n in content}


def _by_name(variables: Sequence[MatVariable]) -> dict[str, MatVariable]:
    return {v.name: v for v in variables}


def _listing(variables: Sequence[MatVariable]) -> str:
    return ", ".join(v.describe() for v in variables) or "no variables"


# what a variable that holds no samples is, for "variable 'x' is ..., not an array of samples"
_KIND_PHRASES = {
    "logical": "a logical array",
    "struct": "a struct",
    "cell": "a cell array",
    "other": "of a class cmtool does not read (a MATLAB object, a function handle, a plain "
             "HDF5 group, ...)",
}


def _first_not_finite(arr: np.ndarray) -> tuple[int, ...] | None:
    """Return the MATLAB index (from 1) of the first NaN or Inf of ``arr``, or None.

    Checked a block of rows at a time, as a Recording checks its samples: a mask of
    the whole variable would cost a byte per sample.
    """
    rows = max(1, FINITE_CHECK_BLOCK // max(1, arr[:1].size))
    for start in range(0, arr.shape[0], rows):
        part = arr[start:start + rows]
        if not np.isfinite(part).all():
            first = np.argwhere(~np.isfinite(part))[0]
            return (start + int(first[0]) + 1, *(int(i) + 1 for i in first[1:]))
    return None


def _refused(path: Path, exc: CmtoolError, read: Sequence[tuple[MatVariable, Any]]
             ) -> RecordingError:
    """Return the error for the Recording of variables ``read`` that refused with ``exc``.

    A NaN or Inf sample is named by its variable and MATLAB index, which the
    Recording does not know; it is looked for only once the Recording refused, so
    that the samples of a file that is read are checked once, by the Recording.
    """
    for var, value in read:
        arr = np.asarray(value)
        at = _first_not_finite(arr) if arr.dtype.kind == "f" else None
        if at is not None:
            return RecordingError(f"{path.name}: variable {var.name!r} holds "
                                  f"{arr[tuple(i - 1 for i in at)]} at "
                                  f"{var.name}({', '.join(map(str, at))}), not a finite "
                                  "sample.")
    return RecordingError(f"{path.name}: {exc}")


def _samples(path: Path, var: MatVariable, value: Any) -> np.ndarray:
    """Return the samples of ``var`` as float64, shape (n_channels, n_samples).

    Not checked for NaN and Inf: the Recording made of them is (see :func:`_refused`).
    """
    where = f"{path.name}: variable {var.name!r}"
    if var.kind == "text" or isinstance(value, str):
        raise RecordingError(f"{where} holds text, not samples.")
    if var.kind != "numeric":
        raise RecordingError(f"{where} is {_KIND_PHRASES.get(var.kind, var.kind)}, not an "
                             "array of samples.")
    arr = np.asarray(value)
    if np.iscomplexobj(arr):
        raise RecordingError(f"{where} holds complex numbers, not samples.")
    if arr.dtype.kind not in "fiu":
        raise RecordingError(f"{where} holds {arr.dtype} values, not samples.")
    if arr.size < 2:
        raise RecordingError(f"{where} holds {arr.size} value(s), not a signal.")
    if arr.ndim == 1:
        return arr.astype(np.float64)[np.newaxis, :]
    if arr.ndim != 2:
        raise RecordingError(f"{where} has {arr.ndim} dimensions; a recording is a vector "
                             "or a matrix with one channel per column.")
    if arr.shape[0] == arr.shape[1]:
        raise RecordingError(f"{where} is a square {arr.shape[0]}x{arr.shape[1]} matrix; "
                             "which axis is time is ambiguous.")
    # time runs along the longer axis (MATLAB's convention: one channel per column)
    arr = arr.T if arr.shape[0] > arr.shape[1] else arr
    return arr.astype(np.float64)


def _file_fs(path: Path, variables: Sequence[MatVariable], given: float | None = None
             ) -> float | None:
    """Return the sample rate: ``given``, checked against the file's, or else the file's.

    With ``given``, each of the file's rate variables that holds a positive number
    must agree with it; one that holds none (0, NaN) is ignored with a warning.
    """
    found = [v for v in variables if v.kind == "numeric" and v.size == 1
             and v.name.lower().replace("_", "") in _FS_NAMES]
    names = [v.name for v in found]
    if not names:
        return given
    if len(names) > 1 and given is None:
        raise RecordingError(f"{path.name}: several sample-rate variables ({', '.join(names)}); "
                             "give fs.")
    values = _read_values(path, found)
    for name in names:
        value = values[name]
        try:
            rate = check_fs(np.asarray(value).ravel()[0])
        except InvalidParameterError:
            if given is None:
                raise RecordingError(f"{path.name}: the sample rate {name} = {value!r} is not "
                                     "a positive number.") from None
            logger.warning("%s: the sample rate %s = %r is not a positive number; it is "
                           "ignored, fs = %g Hz is used", path.name, name, value, given)
            continue
        if given is None:
            return rate
        if not math.isclose(given, rate):
            raise RecordingError(f"{path.name}: fs = {given:g} Hz contradicts the file's sample "
                                 f"rate {rate:g} Hz" + (f" ({name})" if len(names) > 1 else "")
                                 + "; leave fs out to use the file's.")
    return given


def read_mat(path: str | Path, *, variable: str | Sequence[str] | None = None,
             fs: float | None = None, unit: str = "g",
             channels: str | Sequence[str] | None = None,
             bearing: str | Path | BearingGeometry | None = None,
             condition: OperatingCondition | None = None) -> Recording:
    """Read the samples of any MATLAB .mat file (v4 to v7.3).

    Parameters
    ----------
    path : str or Path
    variable : str or sequence of str, optional
        The variable(s) holding the samples: a vector (one channel), or a
        matrix with time along its longer axis (one channel per column or row).
        Several variables of the same length become several channels. Default:
        the only numeric variable with more than one element (scalars are
        metadata); it is an error when there are several.
    fs : float, optional
        Sample rate [Hz]. Default: the file's scalar ``fs``,
        ``SampleFrequency``, ``SamplingFrequency``, ``SampleRate`` or
        ``SamplingRate`` variable (any case, underscores ignored); it is an
        error when the file has none or several. A given ``fs`` is used
        whatever the file has, but must agree with each of its rate variables
        that holds a positive number (it is an error when ``fs`` contradicts
        one); a rate variable that holds none (0, negative, NaN) is ignored,
        with a logged warning.
    unit : str, optional
        Unit of every channel (default ``'g'``); .mat files rarely say. A
        variable of an integer class (``int16``, ...) is read in it as it is,
        with a logged warning: such values are often a converter's raw counts.
    channels : str or sequence of str, optional
        Channel names, one per channel (a string is one name); default the
        variable name (``NAME_0``, ``NAME_1``, ... for the columns of a matrix).
    bearing : str, Path or BearingGeometry, optional
        Catalogue name, geometry file or geometry; attached to the recording.
    condition : OperatingCondition, optional
        The race speeds and load; attached to the recording.

    Returns
    -------
    Recording

    Raises
    ------
    RecordingError
        If the file is not a readable .mat file, no variable or several could
        be the samples, a variable holds text or is not numeric, or the sample
        rate is missing or contradicted.

    Examples
    --------
    >>> import tempfile, numpy as np, scipy.io
    >>> with tempfile.TemporaryDirectory() as tmp:
    ...     scipy.io.savemat(f"{tmp}/r.mat", {"z10_1": np.ones((500, 1)), "fs": 1e3})
    ...     rec = read_mat(f"{tmp}/r.mat")
    >>> rec.channel_names, rec.fs, rec.n_samples
    (('z10_1',), 1000.0, 500)
    """
    fs_given = None if fs is None else check_fs(fs)
    if condition is not None and not isinstance(condition, OperatingCondition):
        raise InvalidParameterError(f"condition must be an OperatingCondition or None, got "
                                    f"{type(condition).__name__}.")
    geometry = None if bearing is None else get_bearing(bearing)
    path = input_file(path)
    variables = mat_variables(path)
    by_name = _by_name(variables)
    if variable is None:
        candidates = [v for v in variables if v.kind == "numeric" and v.size > 1]
        if len(candidates) != 1:
            found = "no numeric array" if not candidates else \
                f"{len(candidates)} arrays ({_listing(candidates)})"
            if not variables:  # nothing to name
                raise RecordingError(f"{path.name}: the file holds no variables, no samples.")
            raise RecordingError(f"{path.name}: {found} could be the samples; name the "
                                 f"variable, {option_text('--variable NAME', 'variable=NAME')}; "
                                 f"the file has {_listing(variables)}.")
        chosen = candidates
    else:
        names = ([variable] if isinstance(variable, str) else
                 list(variable) if isinstance(variable, Sequence) else [])
        if not names or not all(isinstance(n, str) for n in names):
            raise InvalidParameterError("Invalid value for the 'variable' parameter. Allowed "
                                        "values are variable names, but got "
                                        f"{variable!r} instead.")
        missing = [n for n in names if n not in by_name]
        if missing:
            raise RecordingError(f"{path.name}: no variable {missing[0]!r}; the file has "
                                 f"{_listing(variables)}.")
        chosen = [by_name[n] for n in names]
    values = _read_values(path, chosen)
    blocks = [_samples(path, v, values.get(v.name)) for v in chosen]
    dtypes = [(v.name, np.asarray(values.get(v.name)).dtype) for v in chosen]
    integers = [(name, dtype) for name, dtype in dtypes if dtype.kind in "iu"]
    lengths = [b.shape[1] for b in blocks]  # in the order of the names, to line up with them
    if len(set(lengths)) != 1:
        raise RecordingError(f"{path.name}: the variables {[v.name for v in chosen]} have "
                             f"different lengths {lengths}.")
    data = np.vstack(blocks)
    if channels is None:
        channels = [v.name if b.shape[0] == 1 else f"{v.name}_{i}"
                    for v, b in zip(chosen, blocks, strict=True) for i in range(b.shape[0])]
    channels = [channels] if isinstance(channels, str) else list(channels)  # not its letters
    if len(channels) != data.shape[0]:
        raise RecordingError(f"{path.name}: {len(channels)} channel name(s) for "
                             f"{data.shape[0]} channel(s).")
    rate = _file_fs(path, variables, fs_given)
    if rate is None:
        # diagnose and trend take no --fs: convert does
        raise RecordingError(f"{path.name}: the file stores no sample rate; "
                             f"{option_text(convert_hint(path, ['fs']), 'fs=VALUE')}.")
    names_text = ", ".join(v.name for v in chosen)
    try:
        recording = Recording(
            data=data, fs=rate,
            channels=tuple(Channel(name=c, unit=unit) for c in channels),
            bearing=geometry, condition=condition,
            metadata={"original_file": name_text(path), "variable": names_text},
            processing=(f"imported from MATLAB file {name_text(path)} (variable "
                        f"{names_text})",),
        )
    except CmtoolError as exc:
        raise _refused(path, exc, [(v, values.get(v.name)) for v in chosen]) from None
    for name, kind in integers:  # an ADC's counts read as g are thousands of g, without a word
        logger.warning("%s: variable %r holds integers (%s), read as samples in %s as they "
                       "are; if they are raw counts of a converter, scale them to %s first",
                       path.name, name, kind, unit, unit)
    return recording


def is_cwru_mat(path: str | Path) -> bool:
    """Return True if ``path`` is a .mat file with CWRU ``XNNN_DE_time``-style variables."""
    if not is_mat(path):
        return False
    try:
        return any(_CWRU_VAR.match(v.name) for v in mat_variables(path))
    except RecordingError:
        return False


def is_mfpt_mat(path: str | Path) -> bool:
    """Return True if ``path`` is a .mat file with an MFPT ``bearing`` struct."""
    if not is_mat(path):
        return False
    try:
        return any(v.name == "bearing" and v.kind == "struct" for v in mat_variables(path))
    except RecordingError:
        return False


def read_cwru_mat(path: str | Path, *, fs: float,
                  bearing: str | Path | BearingGeometry = "skf-6205",
                  rpm: float | None = None, radial_load: float = 0.0,
                  channels: str | Sequence[str] | None = None) -> Recording:
    """Read a CWRU Bearing Data Center record.

    Parameters
    ----------
    path : str or Path
        A ``.mat`` file with variables ``XNNN_DE_time``, ``XNNN_FE_time``,
        ``XNNN_BA_time`` (acceleration in g) and optionally ``XNNNRPM``.
    fs : float
        Sample rate [Hz]; the files do not store it. 12000 or 48000, the two
        rates of the data set (drive-end records at either, fan-end ones at
        12 kHz, the normal baselines 97-100 at 48 kHz); any other is refused.
    bearing : str, Path or BearingGeometry, optional
        The monitored bearing; default the drive-end SKF 6205.
    rpm : float or None, optional
        Shaft (inner-race) speed [rpm]; default the file's ``XNNNRPM``.
    radial_load : float, optional
        Radial load [N] if known (the data set gives motor load in hp only).
    channels : {'DE', 'FE', 'BA'} or a non-empty sequence of them, optional
        Channels to keep, in order; default all present. A string is one name.

    Returns
    -------
    Recording
        Channels named ``DE``, ``FE``, ``BA`` in g; outer race stationary.
    """
    fs = check_fs(fs)
    if fs not in _CWRU_RATES:  # another rate would put every fault frequency off
        raise InvalidParameterError(
            f"CWRU records are sampled at 12000 or 48000 Hz, not at fs = {fs:g} Hz; give one "
            "of those two rates.")
    geometry = get_bearing(bearing)
    path = input_file(path)
    variables = mat_variables(path)
    found: dict[str, tuple[int, MatVariable]] = {}
    rpm_vars = [v for v in variables if re.fullmatch(r"X\d+RPM", v.name)]
    record = _cwru_record(path, variables, rpm_vars, rpm)
    for var in variables:
        m = _CWRU_VAR.match(var.name)
        if m and int(m.group(1)) == record:
            found.setdefault(m.group(2), (record, var))
    if not found:
        raise RecordingError(f"{path.name}: no CWRU variables XNNN_DE_time/_FE_time/_BA_time "
                             f"(found {sorted(v.name for v in variables)}).")
    if isinstance(channels, str):  # one name, not its letters ("no D channel")
        channels = [channels]
    wanted = list(channels) if channels is not None else [c for c in ("DE", "FE", "BA")
                                                          if c in found]
    if not wanted:  # "channels [] have different lengths []"
        raise invalid("channels", "None (all present) or a non-empty sequence of 'DE', 'FE' "
                      "and 'BA'", channels)
    for ch in wanted:
        if ch not in found:
            raise RecordingError(f"{path.name}: no {ch} channel; the file has "
                                 f"{', '.join(sorted(found))}.")
    # the record's own speed where the file has several (XNNNRPM of its number)
    rpm_vars = [v for v in rpm_vars if int(v.name[1:-3]) == record] or rpm_vars
    read_rpm = rpm is None and bool(rpm_vars)
    values = _read_values(path, [found[c][1] for c in wanted]
                          + ([rpm_vars[0]] if read_rpm else []))
    blocks = [_samples(path, found[c][1], values.get(found[c][1].name)) for c in wanted]
    if any(b.shape[0] != 1 for b in blocks):
        raise RecordingError(f"{path.name}: a CWRU channel must be a vector.")
    lengths = [b.shape[1] for b in blocks]  # in the order of the channels named
    if len(set(lengths)) != 1:
        raise RecordingError(f"{path.name}: channels {wanted} have different lengths "
                             f"{lengths}.")
    data = np.vstack(blocks)
    if rpm is None:
        if not rpm_vars:
            raise RecordingError(f"{path.name}: no XNNNRPM variable; give the speed (rpm).")
        raw = values.get(rpm_vars[0].name)
        if rpm_vars[0].kind != "numeric" or np.asarray(raw).size != 1:
            raise RecordingError(f"{path.name}: variable {rpm_vars[0].name!r} does not hold "
                                 "one speed; give the speed (rpm).")
        rpm = float(np.asarray(raw).ravel()[0])
    if record in _CWRU_48K_BASELINES and fs != 48000:
        logger.warning("%s: CWRU normal baseline %d is 48 kHz data, read here at %g Hz",
                       path.name, record, fs)
    try:
        condition = OperatingCondition.from_rpm(rpm, 0.0, radial_load=radial_load)
        return Recording(
            data=data, fs=fs,
            channels=tuple(Channel(name=c, unit="g", location=_CWRU_LOCATIONS[c])
                           for c in wanted),
            bearing=geometry, condition=condition,
            metadata={"source": "CWRU Bearing Data Center", "record": record,
                      "original_file": name_text(path)},
            processing=(f"imported from CWRU record {record} ({name_text(path)})",),
        )
    except CmtoolError as exc:
        raise _refused(path, exc, [(found[c][1], values.get(found[c][1].name))
                                   for c in wanted]) from None


def _cwru_record(path: Path, variables: Sequence[MatVariable],
                 rpm_vars: Sequence[MatVariable], rpm: float | None) -> int | None:
    """Return the number of the CWRU record to read (None: the file has no CWRU variable).

    A file may hold the variables of two records: the channels of one with the
    speed of the other would be read as one record. The record with the only
    XNNNRPM variable is read then, with a warning; it is an error when that does
    not single one out.
    """
    records = sorted({int(m.group(1)) for v in variables if (m := _CWRU_VAR.match(v.name))})
    if len(records) <= 1:
        return records[0] if records else None
    timed = [(int(v.name[1:-3]), v.name) for v in rpm_vars if int(v.name[1:-3]) in records]
    if rpm is None and len(timed) == 1:
        logger.warning("%s: the file holds the variables of CWRU records %s; record %d, the "
                       "one with a speed (%s), is read", path.name,
                       ", ".join(map(str, records)), *timed[0])
        return timed[0][0]
    raise RecordingError(
        f"{path.name}: the file holds the variables of {len(records)} CWRU records "
        f"({', '.join(map(str, records))}), and its speed variables do not say which one it "
        "is; read one as a plain .mat file, "
        f"{option_text('--variable X..._DE_time', 'variable=X..._DE_time')}, with its speed.")


def _field(struct: dict[str, Any], name: str, path: Path) -> Any:
    if name not in struct:
        raise RecordingError(f"{path.name}: the 'bearing' struct lacks the field {name!r} "
                             f"(has {sorted(struct)}).")
    return struct[name]


def _number(struct: dict[str, Any], name: str, path: Path) -> float:
    value = np.asarray(_field(struct, name, path))
    if value.dtype.kind not in "fiu" or value.size != 1:
        raise RecordingError(f"{path.name}: the 'bearing' field {name!r} is not one number "
                             f"({value!r}).")
    return float(value.ravel()[0])


def read_mfpt_mat(path: str | Path, *,
                  bearing: str | Path | BearingGeometry = "mfpt") -> Recording:
    """Read an MFPT Society bearing fault data set record.

    Parameters
    ----------
    path : str or Path
        A ``.mat`` file with a struct ``bearing`` holding ``gs`` (acceleration,
        g), ``sr`` or ``rate`` fields (sample rate; shaft rate in Hz) and
        ``load`` (radial load in lbf, as a string or number).
    bearing : str, Path or BearingGeometry, optional
        Default the MFPT test bearing.

    Returns
    -------
    Recording
        One channel ``gs`` in g; shaft speed from ``rate``, outer race
        stationary, load converted to N.
    """
    geometry = get_bearing(bearing)
    path = input_file(path)
    variables = _by_name(mat_variables(path))
    if "bearing" not in variables:
        raise RecordingError(f"{path.name}: no MFPT 'bearing' struct.")
    struct = _read_values(path, [variables["bearing"]]).get("bearing")
    if variables["bearing"].kind != "struct" or not isinstance(struct, dict):
        raise RecordingError(f"{path.name}: 'bearing' is not a struct.")
    gs_var = MatVariable("bearing.gs", (), "numeric")
    gs = _samples(path, gs_var, _field(struct, "gs", path))
    if gs.shape[0] != 1:
        raise RecordingError(f"{path.name}: the 'bearing' field 'gs' must be a vector.")
    sr = _number(struct, "sr", path)
    rate = _number(struct, "rate", path)
    load_n = 0.0
    if "load" in struct:
        raw = struct["load"]
        try:
            load_n = float(np.asarray(raw).ravel()[0]) * _LBF
        except (ValueError, IndexError, TypeError):
            logger.warning("%s: unreadable load %r; using 0 N", path.name, raw)
    try:
        fs = check_fs(sr)
        return Recording(
            data=gs, fs=fs, channels=(Channel(name="gs", unit="g"),),
            bearing=geometry,
            condition=OperatingCondition(inner_race_hz=rate, outer_race_hz=0.0,
                                         radial_load=load_n),
            metadata={"source": "MFPT Society bearing fault data set",
                      "original_file": name_text(path)},
            processing=(f"imported from MFPT file {name_text(path)}",),
        )
    except CmtoolError as exc:
        raise _refused(path, exc, [(gs_var, _field(struct, "gs", path))]) from None
