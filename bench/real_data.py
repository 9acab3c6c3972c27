"""The real recordings of ``../shared/data/real`` (MANIFEST.json), as cmtool reads them.

Nothing here is a diagnosis: each record's labels, sample rate, shaft speed
and bearing geometry come from the manifest, and the samples through
cmtool's importers (:func:`cmtool.io.read_recording`). The manifest's caveats
decide which records count as having a documented geometry: the UESTC
geometry is assumed (catalogue ratio, assumed ball size) and its speeds are
estimated from the spectrum; the CWRU 0.028 in records may come from another
bearing make (a second-hand source), which is flagged. Smith & Randall's
(2015) diagnosability grades of the 12 kHz drive-end records are attached.

An entry this module cannot read (an unknown label, a missing field, a file
that contradicts it) becomes a record with a ``problem``: every other record
is still read and scored, and the problem is reported with the entry's name.

The folder lives beside the checkout (or where ``CMTOOL_REAL_DATA`` says),
never inside it.
"""

from __future__ import annotations

import json
import math
import os
import re
from dataclasses import dataclass
from pathlib import Path

from cmtool import OperatingCondition, Recording, RecordingError
from cmtool.bearing import BearingGeometry
from cmtool.io import read_mat, read_mfpt_mat

REPO = Path(__file__).resolve().parents[1]
EXPLICIT = "CMTOOL_REAL_DATA" in os.environ  # a folder named by the user must be there
ROOT = Path(os.environ.get("CMTOOL_REAL_DATA", REPO.parent / "shared" / "data" / "real"))
# the manifest's spellings of a class and others a manifest writer may use (lower case,
# words joined by "_")
LABELS = {"inner": "inner_race", "inner_race": "inner_race", "ir": "inner_race",
          "outer": "outer_race", "outer_race": "outer_race", "or": "outer_race",
          "ball": "rolling_element", "rolling_element": "rolling_element",
          "roller": "rolling_element", "healthy": "healthy", "normal": "healthy",
          "baseline": "healthy", "none": "healthy"}
# a data set by a word of its name
DATASETS = (("CWRU", ("CWRU", "Case Western")), ("MFPT", ("MFPT", "Machinery Failure")),
            ("HIT-SM", ("HIT-SM", "Harbin")), ("UESTC", ("UESTC", "Electronic Science")))


@dataclass(frozen=True)
class Record:
    """One manifest entry, in cmtool's terms (``problem``: why it cannot be read)."""

    file: str
    dataset: str
    label: str
    fs: float
    rpm: float
    bearing: BearingGeometry | None
    documented: bool        # geometry from the data set's documentation, not assumed
    caveat: str             # a doubt about the geometry that the manifest states
    grade: str | None       # Smith & Randall's grade (12 kHz drive end only)
    size_mm: float | None   # the defect's length along the rolling direction
    variable: str
    position: str = ""      # an outer-race defect's clock position ("6:00"), where stated
    problem: str = ""


def available(root: Path = ROOT) -> bool:
    """Whether the folder and its manifest are there."""
    return (root / "MANIFEST.json").is_file()


class ManifestError(ValueError):
    """The manifest as a whole cannot be read (not JSON, or no list of files)."""


def manifest_entries(root: Path = ROOT) -> list:
    """The manifest's ``files`` list; :class:`ManifestError` says what is wrong with it."""
    path = root / "MANIFEST.json"
    try:
        manifest = json.loads(path.read_text(encoding="utf-8"))
    except (OSError, UnicodeDecodeError, json.JSONDecodeError) as exc:
        raise ManifestError(f"{path}: not a readable JSON manifest ({exc})") from None
    files = manifest.get("files") if isinstance(manifest, dict) else None
    if not isinstance(files, list):
        raise ManifestError(f"{path}: holds no list of files (a 'files' array)")
    return files


def grades(root: Path = ROOT) -> dict[str, str] | None:
    """Smith & Randall's grade per 12 kHz drive-end record number; None without the file."""
    path = root / "smith_randall_grades.json"
    return json.loads(path.read_text())["grades_12k_drive_end"] if path.is_file() else None


def _number_of(d: dict, key: str) -> float:
    value = d.get(key)
    if isinstance(value, bool) or not isinstance(value, (int, float, str)):
        raise ValueError(f"{key} is {value!r}, not a number")
    try:
        return float(value)
    except ValueError:
        raise ValueError(f"{key} is {value!r}, not a number") from None


def _mm(d: dict, name: str) -> float | None:
    """``name`` in mm, from ``name_mm`` or ``name_in``; None when neither is given."""
    if d.get(f"{name}_mm") is not None:
        return _number_of(d, f"{name}_mm")
    if d.get(f"{name}_in") is not None:
        return 25.4 * _number_of(d, f"{name}_in")
    return None


def _geometry(entry: dict) -> BearingGeometry:
    b = entry["bearing"]
    if not isinstance(b, dict):
        raise ValueError(f"bearing is {b!r}, not a table of dimensions")
    size = {}
    for name in ("element_diameter", "pitch_diameter"):
        size[name] = _mm(b, name)
        if size[name] is None:
            raise ValueError(f"bearing has neither {name}_mm nor {name}_in")
    angle = 0.0 if b.get("contact_angle_deg") is None else _number_of(b, "contact_angle_deg")
    return BearingGeometry(designation=str(b.get("model", entry["file"]))[:60],
                           n_elements=int(_number_of(b, "rolling_elements")),
                           element_diameter=size["element_diameter"] * 1e-3,
                           pitch_diameter=size["pitch_diameter"] * 1e-3,
                           contact_angle=math.radians(angle), element_type="ball")


def _documented(entry: dict, dataset: str) -> bool:
    # UESTC's geometry is assumed (issue 11); elsewhere the manifest says so where it is
    source = str(entry["bearing"].get("geometry_source") or "")
    return dataset != "UESTC" and "assum" not in source.lower()


def _label(entry: dict) -> str:
    raw = entry.get("fault_label")
    key = re.sub(r"[\s_-]+", "_", raw.strip().lower()) if isinstance(raw, str) else None
    if key not in LABELS:
        raise ValueError(f"fault_label {raw!r} is not a known class (inner, outer, ball, "
                         "healthy, or another spelling of one)")
    return LABELS[key]


def _dataset(text: str) -> str:
    for name, words in DATASETS:
        if any(w.lower() in text.lower() for w in words):
            return name
    return text.split()[0] if text.split() else "unknown"


def _number(entry: dict, name: str) -> str:
    n = entry.get("record_number")
    if isinstance(n, (int, float)) and not isinstance(n, bool) and float(n).is_integer():
        return str(int(n))
    if isinstance(n, str) and n.strip().isdigit():
        return n.strip()
    m = re.match(r"\d+", Path(name).stem.rsplit("_", 1)[-1])  # cwru_12k_de_144@3 -> 144
    return m.group(0) if m else ""


def _position(entry: dict) -> str:
    text = f"{entry.get('outer_race_fault_position') or ''} {entry.get('fault_size') or ''}"
    m = re.search(r"(\d{1,2}):(\d\d)", text)
    return f"{int(m.group(1))}:{m.group(2)}" if m else ""


def _size_mm(entry: dict, geo: BearingGeometry, label: str) -> float | None:
    """The defect's length along the rolling direction [mm], from the manifest."""
    given = _mm(entry, "fault_size")
    if given:
        return given
    text = str(entry.get("fault_size") or "")
    if m := re.search(r"(\d+(?:\.\d+)?)\s*deg arc", text):  # an arc of the raceway
        sign = 1.0 if label == "outer_race" else -1.0
        radius = 0.5 * (geo.pitch_diameter + sign * geo.element_diameter)
        return math.radians(float(m.group(1))) * radius * 1e3
    if m := re.search(r"(\d+(?:\.\d+)?)\s*mm wide", text):
        return float(m.group(1))
    return None


def _variable(entry: dict) -> str:
    """The channel the manifest analysed, else the faulted bearing's, else the first."""
    names = [str(c["variable"]) for c in entry["channels"]]
    if not names:
        raise ValueError("no channels")
    checked = entry.get("verification")
    said = checked.get("analysed_channel") if isinstance(checked, dict) else None
    if said in names:
        return said
    if "fan" in str(entry.get("faulted_bearing") or "").lower():
        return next((v for v in names if "_FE_" in v), names[0])
    return names[0]


def _record(entry: dict, graded: dict[str, str]) -> Record:
    name = str(entry["file"])
    dataset = _dataset(str(entry.get("dataset") or ""))
    label = _label(entry)
    geo = _geometry(entry)
    caveat = ("0.028 in fault: the bearing may be of another make"
              if entry.get("fault_size_in") == 0.028 else "")
    return Record(
        file=name, dataset=dataset, label=label, fs=_number_of(entry, "sampling_rate_hz"),
        rpm=_number_of(entry, "shaft_speed_rpm"), bearing=geo,
        documented=_documented(entry, dataset), caveat=caveat,
        grade=graded.get(_number(entry, name)) if "12k_de" in name else None,
        size_mm=_size_mm(entry, geo, label), variable=_variable(entry),
        position=_position(entry) if label == "outer_race" else "")


def records(root: Path = ROOT) -> list[Record]:
    """Every record of the manifest, in its order; an unreadable entry says why.

    Raises :class:`ManifestError` when the manifest itself cannot be read.
    """
    graded = grades(root) or {}
    out = []
    for i, e in enumerate(manifest_entries(root)):
        try:
            out.append(_record(e, graded))
        except (KeyError, TypeError, ValueError, IndexError, AttributeError) as exc:
            name = str(e.get("file", f"entry {i}")) if isinstance(e, dict) else f"entry {i}"
            why = f"missing field {exc}" if isinstance(exc, KeyError) else str(exc)
            out.append(Record(file=name, dataset=_dataset(str(e.get("dataset") or ""))
                              if isinstance(e, dict) else "unknown", label="unknown",
                              fs=math.nan, rpm=math.nan, bearing=None, documented=False,
                              caveat="", grade=None, size_mm=None, variable="",
                              problem=f"manifest entry: {why}"))
    return out


def recording(rec: Record, root: Path = ROOT) -> Recording:
    """The record's analysed channel with the manifest's sample rate, bearing and speed.

    Raises ValueError for an entry with a ``problem``, and
    :class:`cmtool.RecordingError` (a ValueError) for a file that is missing or
    contradicts its entry.
    """
    if rec.problem:
        raise ValueError(rec.problem)
    path = root / rec.file
    condition = OperatingCondition.from_rpm(rec.rpm)
    if rec.variable == "bearing.gs":
        r = read_mfpt_mat(path)
        if not math.isclose(r.fs, rec.fs, rel_tol=1e-6):
            raise RecordingError(f"{path.name}: the file's sample rate ({r.fs:g} Hz) "
                                 f"contradicts the manifest's ({rec.fs:g} Hz)")
        return Recording(data=r.data, fs=r.fs, channels=r.channels, bearing=rec.bearing,
                         condition=condition)
    # The data sets state g (CWRU) or nothing; the diagnosis is scale-free either way.
    return read_mat(path, variable=rec.variable, fs=rec.fs, unit="g", bearing=rec.bearing,
                    condition=condition)
