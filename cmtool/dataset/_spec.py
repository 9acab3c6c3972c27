"""The dataset spec: what to simulate, how to sample it and how to split it.

A spec is a TOML file (or the same mapping in Python) with three tables,
``[dataset]``, ``[parameters]`` and an optional ``[split]``; ``docs/dataset.md``
documents every key. :func:`load_spec` checks all of it, and every sample it
implies, before any simulation starts, and names the offending key.
"""

from __future__ import annotations

import dataclasses
import hashlib
import itertools
import json
import math
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from datetime import date, time
from pathlib import Path
from typing import Any

import numpy as np

from .._json import strict_json
from .._validation import control_character, invalid, memory_shortfall, read_toml
from ..bearing import (
    CATALOGUE,
    BearingGeometry,
    FaultType,
    OperatingCondition,
    RotationSense,
    get_bearing,
)
from ..exceptions import InvalidParameterError
from ._history import HistorySpec, history_designs, parse_history
from ._numbers import spec_number
from ._output import check_new_output, check_out_dir, signal_bytes

__all__ = ["DatasetSpec", "Sample", "estimated_bytes", "load_spec"]

_MAX_FS_HZ = 1e6  # [Hz]

# Keys of each table, with their defaults (None: required or derived).
_DATASET_KEYS: dict[str, Any] = {
    "name": "dataset",
    "seed": None,
    "sampling": "grid",
    "count": None,
    "repeats": 1,
    "duration_s": 1.0,
    "fs_hz": 50_000.0,
    "samples_per_shard": 16,
    "dtype": "float32",
    "compression": "gzip",
    "features": False,
}
_SPLIT_KEYS = {"train", "validation", "test", "group_by"}
_RANGE_KEYS = {"min", "max", "num"}

# Numeric parameters: default, and (lower, upper, lower_open, upper_open) bounds.
_NUMERIC: dict[str, tuple[float | None, tuple[float, float, bool, bool]]] = {
    "fault_size_mm": (0.5, (0.0, math.inf, True, True)),
    "fault_depth_mm": (0.2, (0.0, math.inf, True, True)),
    "fault_position_deg": (0.0, (-360.0, 360.0, False, False)),
    "inner_rpm": (1000.0, (-math.inf, math.inf, True, True)),
    "outer_rpm": (0.0, (-math.inf, math.inf, True, True)),
    "load_n": (300.0, (0.0, math.inf, True, True)),
    "slip": (None, (0.0, 0.5, False, False)),  # the model's bound (ModelParameters.slip)
    "resonance_hz": (None, (0.0, math.inf, True, True)),
    "resonance_damping": (None, (0.0, 1.0, True, True)),
    "snr_db": (None, (-math.inf, math.inf, True, False)),  # inf: no noise
}
# Parameters that mean nothing for a healthy bearing (they collapse to 0 there).
_DEFECT_ONLY = ("fault_size_mm", "fault_depth_mm", "fault_position_deg")
_CATEGORICAL = ("bearing", "fault_type", "rotation")
_PARAMETER_KEYS = (*_CATEGORICAL, *_NUMERIC)
_ROTATIONS = (RotationSense.CO_ROTATION.value, RotationSense.COUNTER_ROTATION.value,
              RotationSense.STATIONARY_OUTER.value)
# Columns a split may be grouped by: the physical parameters of a sample.
GROUPABLE = ("bearing", "fault_type", "fault_size_mm", "fault_depth_mm", "fault_position_deg",
             "inner_rpm", "outer_rpm", "rotation", "load_n", "slip", "resonance_hz",
             "resonance_damping", "snr_db")
SPLITS = ("train", "validation", "test")
# Sampling design and split assignment draw from streams that no sample seed
# (SeedSequence(seed, spawn_key=(index,))) can produce: a different entropy pool.
_DESIGN_STREAM = 0x4C485344  # "LHSD"
_SPLIT_STREAM = 0x53504C54  # "SPLT"
# The plan (every sample's labels and seed, each checked by the model before any work) is
# held in memory: 1e6 samples take about 1.1 GB and 8 minutes on one core to lay out, so a
# spec that a deadline cannot take is refused in that time, not in ten times it. The size
# and the output folder are checked before that, from the sample count alone.
MAX_SAMPLES = 1_000_000
_NYQUIST_MARGIN = 2.5  # fs must be at least this multiple of the highest resonance


@dataclass(frozen=True, slots=True, kw_only=True)
class Sample:
    """One simulation of the dataset: its physical parameters, seed and place.

    Attributes
    ----------
    index : int
        Position in the dataset, from 0; the ``id`` column of the labels.
    shard : int
        Shard that holds it.
    bearing : str
        Key of the bearing in :attr:`DatasetSpec.bearings`.
    fault_type : str
        A :class:`~cmtool.FaultType` value.
    fault_size_mm, fault_depth_mm : float
        Defect width along the raceway and depth [mm] (0 when healthy).
    fault_position_deg : float
        Angular position of the defect at t = 0 [deg] (0 when healthy).
    inner_rpm, outer_rpm : float
        Signed race speeds [rpm].
    load_n : float
        Radial load [N].
    slip, resonance_hz, resonance_damping, snr_db : float
        Model parameters: roller slip ratio, transfer-path resonance [Hz] and
        its damping ratio, signal-to-noise ratio [dB].
    seed : int
        Seed of the sample's random generator, derived from the master seed and
        ``index`` only: ``np.random.default_rng(seed)`` reproduces it.
    split : str
        ``'train'``, ``'validation'``, ``'test'`` or ``''`` without a split.
    asset, measurement_point, start_time : str
        Identity of a history recording (ISO 8601 start time); ``''`` otherwise.
    """

    index: int
    shard: int
    bearing: str
    fault_type: str
    fault_size_mm: float
    fault_depth_mm: float
    fault_position_deg: float
    inner_rpm: float
    outer_rpm: float
    load_n: float
    slip: float
    resonance_hz: float
    resonance_damping: float
    snr_db: float
    seed: int
    split: str = ""
    asset: str = ""
    measurement_point: str = ""
    start_time: str = ""

    @property
    def condition(self) -> OperatingCondition:
        """The operating condition, in SI units."""
        return OperatingCondition.from_rpm(self.inner_rpm, self.outer_rpm,
                                           radial_load=self.load_n)

    @property
    def rotation(self) -> str:
        """Co-rotation, counter-rotation or a stationary race, from the signs."""
        return self.condition.rotation.value


@dataclass(frozen=True, slots=True, kw_only=True)
class DatasetSpec:
    """A validated dataset spec; build it with :func:`load_spec`.

    Attributes
    ----------
    name : str
    seed : int
        Master seed.
    sampling : {'grid', 'lhs'}
    n_samples : int
    duration : float
        Length of each simulated recording [s].
    fs : float
        Sample rate of the output signals [Hz].
    samples_per_shard : int
    dtype : {'float32', 'float64'}
        Type of the stored signals.
    compression : {'gzip', 'lzf', 'none'}
    features : bool
        Whether to export the diagnosis features of each sample.
    bearings : mapping of str to BearingGeometry
    split : mapping of str to float, or None
        Fractions of ``'train'``, ``'validation'`` and ``'test'``.
    group_by : tuple of str
        Label columns whose values define the groups that a split keeps whole.
    source : dict
        The spec as given (JSON-safe), recorded in the manifest.
    history : HistorySpec or None
        The ``[history]`` table, when the spec simulates assets over time.
    """

    name: str
    seed: int
    sampling: str
    n_samples: int
    duration: float
    fs: float
    samples_per_shard: int
    dtype: str
    compression: str
    features: bool
    bearings: Mapping[str, BearingGeometry]
    split: Mapping[str, float] | None
    group_by: tuple[str, ...]
    source: dict = field(repr=False)
    _samples: tuple[Sample, ...] = field(repr=False)
    history: HistorySpec | None = None

    @property
    def n_shards(self) -> int:
        """Number of shards."""
        return -(-self.n_samples // self.samples_per_shard)

    @property
    def samples(self) -> tuple[Sample, ...]:
        """Every sample, in index order."""
        return self._samples

    def shard_samples(self, shard: int) -> tuple[Sample, ...]:
        """Return the samples of shard number ``shard``."""
        start = shard * self.samples_per_shard
        return self._samples[start:start + self.samples_per_shard]

    @property
    def digest(self) -> str:
        """SHA-256 of the canonical JSON of :attr:`source`: two equal specs agree.

        The JSON is the manifest's (``snr_db = inf`` written as null), so the spec
        recorded in a manifest has the digest recorded beside it.
        """
        text = strict_json(self.source, sort_keys=True, separators=(",", ":"))
        return hashlib.sha256(text.encode()).hexdigest()

    @property
    def digests(self) -> tuple[str, ...]:
        """The digests a dataset made from this spec may record: :attr:`digest` first.

        Before the manifest was strict JSON the digest hashed Python's JSON, which
        writes ``snr_db = inf`` as ``Infinity``: a spec holding it also has that
        digest, so that ``--resume`` completes a dataset made then. A spec of
        finite values has the one digest (both JSONs are the same text).
        """
        legacy = hashlib.sha256(json.dumps(self.source, sort_keys=True, separators=(",", ":"))
                                .encode()).hexdigest()
        return (self.digest,) if legacy == self.digest else (self.digest, legacy)

    @property
    def n_time(self) -> int:
        """Number of time samples per channel of each signal."""
        return _n_time(self.duration, self.fs)


def _n_time(duration: float, fs: float) -> int:
    return int(round(duration * fs))


# Parsing -----------------------------------------------------------------------

def _unknown(where: str, keys: Any, allowed: Sequence[str]) -> None:
    extra = sorted(set(keys) - set(allowed))
    if extra:
        name = f"{where}.{extra[0]}" if where else extra[0]
        raise InvalidParameterError(
            f"Unknown key {name!r} in the dataset spec; allowed keys are "
            f"{', '.join(repr(k) for k in sorted(allowed))}."
        )


def _snr_db(key: str, value: Any, bounds: tuple[float, float, bool, bool] | None = None
            ) -> float:
    """One value of ``snr_db``: it may be inf (no noise), which a manifest writes as null."""
    return spec_number(key, math.inf if value is None else value, bounds, infinite=True)


# How one fixed value of a numeric parameter is read (a list or a range stays finite)
_ONE_VALUE = {"snr_db": _snr_db}


def _int(key: str, value: Any, minimum: int) -> int:
    if isinstance(value, bool) or not isinstance(value, int) or value < minimum:
        raise invalid(key, f"integers >= {minimum}", value)
    return value


@dataclass(frozen=True, slots=True)
class _Axis:
    """One numeric parameter: fixed values, or a continuous range."""

    values: tuple[float, ...] | None  # discrete levels (grid, or choices for LHS)
    low: float = math.nan  # continuous range for LHS
    high: float = math.nan

    def grid(self) -> tuple[float, ...]:
        return self.values  # type: ignore[return-value]

    def draw(self, u: np.ndarray) -> np.ndarray:
        if self.values is not None:
            idx = np.minimum((u * len(self.values)).astype(np.int64), len(self.values) - 1)
            return np.asarray(self.values)[idx]
        return self.low + u * (self.high - self.low)


def _numeric_axis(key: str, value: Any, sampling: str,
                  bounds: tuple[float, float, bool, bool],
                  one: Callable[..., float] = spec_number) -> _Axis:
    if isinstance(value, Mapping):
        _unknown(key, value, sorted(_RANGE_KEYS))
        for k in ("min", "max"):
            if k not in value:
                raise InvalidParameterError(f"Range {key!r} lacks its {k!r} key.")
        low = spec_number(f"{key}.min", value["min"], bounds)
        high = spec_number(f"{key}.max", value["max"], bounds)
        if low > high:
            raise InvalidParameterError(
                f"Inverted range {key!r}: min ({low:g}) is greater than max ({high:g})."
            )
        if low == high:
            raise InvalidParameterError(
                f"Empty range {key!r}: min equals max ({low:g}); give a single number "
                "for a fixed value."
            )
        if sampling == "grid":
            if "num" not in value:
                raise InvalidParameterError(
                    f"Range {key!r} needs 'num' (the number of grid levels) with "
                    "sampling = 'grid'."
                )
            num = _int(f"{key}.num", value["num"], 2)
            if num > MAX_SAMPLES:  # a grid holds at least as many samples as one axis levels
                raise invalid(f"{key}.num", f"integers in [2, {MAX_SAMPLES:.0e}] (a grid holds "
                              f"at most {MAX_SAMPLES:.0e} samples)", num)
            return _Axis(tuple(float(v) for v in np.linspace(low, high, num)))
        if "num" in value:
            raise InvalidParameterError(
                f"'{key}.num' is only used with sampling = 'grid'; a range is continuous "
                "with sampling = 'lhs'."
            )
        return _Axis(None, low, high)
    if isinstance(value, list):
        if not value:
            raise InvalidParameterError(f"Empty range {key!r}: the list of values is empty.")
        levels = [spec_number(f"{key}[{i}]", v, bounds) for i, v in enumerate(value)]
        if len(set(levels)) != len(levels):
            raise InvalidParameterError(f"Repeated values in {key!r}: {levels}.")
        return _Axis(tuple(levels))
    return _Axis((one(key, value, bounds),))


def _choices(key: str, value: Any, allowed: Sequence[str]) -> tuple[str, ...]:
    items = value if isinstance(value, list) else [value]
    if not items:
        raise InvalidParameterError(f"Empty range {key!r}: the list of values is empty.")
    out = []
    for i, item in enumerate(items):
        name = f"{key}[{i}]" if isinstance(value, list) else key
        if not isinstance(item, str) or item not in allowed:
            raise invalid(name, ", ".join(repr(a) for a in allowed), item)
        out.append(item)
    if len(set(out)) != len(out):
        raise InvalidParameterError(f"Repeated values in {key!r}: {out}.")
    return tuple(out)


def _bearings(value: Any, base_dir: Path | None) -> dict[str, BearingGeometry]:
    key = "parameters.bearing"
    items = value if isinstance(value, list) else [value]
    if not items:
        raise InvalidParameterError(f"Empty range {key!r}: the list of bearings is empty.")
    out: dict[str, BearingGeometry] = {}
    for i, item in enumerate(items):
        name = f"{key}[{i}]" if isinstance(value, list) else key
        try:
            if isinstance(item, Mapping):
                geometry = BearingGeometry.from_dict(item)
                label = geometry.designation or f"custom-{i}"
            elif isinstance(item, str):
                target: str | Path = item
                if item.strip().lower().endswith((".toml", ".json")) and base_dir is not None:
                    target = base_dir / item
                geometry = get_bearing(target)
                label = geometry.designation or Path(item).stem
            else:
                raise invalid(name, "catalogue names, geometry files or tables", item)
        except InvalidParameterError as exc:
            raise InvalidParameterError(f"Impossible or unknown bearing {name!r}: {exc}") from None
        _check_catalogue_label(name, label, geometry)
        if label in out:
            raise InvalidParameterError(f"Repeated bearing {label!r} in {key!r}.")
        out[label] = geometry
    return out


def _check_catalogue_label(name: str, label: str, geometry: BearingGeometry) -> None:
    """Refuse a table or file that takes a catalogue designation for another geometry.

    The label names the bearing in ``labels.csv`` and is what ``group_by`` and a
    join with another dataset go by: a 10-roller geometry labelled ``nu1004``
    would pass for the catalogue's 13 rollers. The bore and outside diameters
    are descriptive only (no model uses them), so they may differ.
    """
    make = CATALOGUE.get(label.strip().lower())
    if make is None:
        return
    ignore = {"designation": label, "bore_diameter": None, "outside_diameter": None}
    if dataclasses.replace(geometry, **ignore) != dataclasses.replace(make(), **ignore):
        raise InvalidParameterError(
            f"Bearing {name!r} has the catalogue designation {label!r} but another geometry "
            f"than the catalogue's {label!r}: give it a designation of its own (or none, "
            "for a 'custom-N' label), or give the catalogue name alone.")


def _model_defaults() -> dict[str, float]:
    """Slip, resonance and SNR that the model uses when the spec does not set them."""
    from ..model import ModelParameters

    p = ModelParameters()
    return {
        "slip": float(p.slip),
        "resonance_hz": float(p.transfer_frequency),
        "resonance_damping": float(p.transfer_damping),
        "snr_db": float(p.snr_db) if p.snr_db is not None else math.inf,
    }


def _sample_seed(master: int, index: int) -> int:
    """Return the seed of sample ``index``: 63 bits of its SeedSequence."""
    state = np.random.SeedSequence(master, spawn_key=(index,)).generate_state(1, np.uint64)
    return int(state[0] >> np.uint64(1))


def load_spec(spec: str | Path | Mapping[str, Any], *,
              base_dir: str | Path | None = None,
              out_dir: str | Path | None = None,
              resume: bool | None = None) -> DatasetSpec:
    """Read and check a dataset spec, and lay out every sample it implies.

    Parameters
    ----------
    spec : str, Path or mapping
        A TOML file, or the same tables as a mapping.
    base_dir : str or Path, optional
        Folder against which bearing geometry files are resolved; default the
        spec file's folder (or the working directory for a mapping).
    out_dir : str or Path, optional
        The output folder the dataset is for. As soon as the sample count is
        known, before the samples are laid out (minutes for a million), a folder
        whose parent does not exist is refused, and so are signals that cannot
        fit on its disk when it holds no earlier run (the check
        :func:`generate_dataset` makes, with the same estimate). First of all,
        before the spec is read, an existing ``out_dir`` that is a file or a
        folder holding something other than a dataset is refused.
    resume : bool or None, optional
        Whether the run will resume a dataset in ``out_dir``: with False, a
        folder that already holds one is refused first of all, as
        :func:`generate_dataset` refuses it; None (default) leaves it to the run.

    Returns
    -------
    DatasetSpec

    Raises
    ------
    InvalidParameterError
        For an unknown key (named), an empty or inverted range, a value out of
        bounds, an impossible bearing or defect geometry, or a sample rate too
        low for the transfer-path resonance; the message names the key. With
        ``out_dir``, for its missing parent folder, a disk too small, or a
        folder that holds something else (or a dataset, with ``resume=False``).

    Examples
    --------
    >>> spec = load_spec({
    ...     "dataset": {"seed": 7, "duration_s": 0.1, "samples_per_shard": 4},
    ...     "parameters": {"fault_type": ["none", "outer_race"],
    ...                    "load_n": {"min": 100, "max": 300, "num": 3}},
    ... })
    >>> print(spec.n_samples, spec.n_shards, spec.samples[1].fault_type, spec.samples[1].load_n)
    6 2 none 200.0
    """
    if isinstance(spec, str | Path):
        path = Path(spec)
        raw = read_toml(path, "dataset spec")
        if base_dir is None:
            base_dir = path.parent
    elif isinstance(spec, Mapping):
        raw = _plain_copy(spec)
    else:
        raise TypeError(f"spec must be a path or a mapping, got {type(spec).__name__}")
    base = None if base_dir is None else Path(base_dir)
    if isinstance(out_dir, str) and not out_dir:  # as a Path, "" would be the working folder
        raise InvalidParameterError(f"The output folder is {out_dir!r}: name a folder.")
    out = None if out_dir is None else Path(out_dir).resolve()
    if out is not None:  # cheap, and nothing else matters if the folder is refused
        check_out_dir(out, resume)
    return _parse(raw, base, out)


def _plain_copy(value: Any) -> Any:
    """Return a deep copy of a spec mapping as :func:`read_toml` gives a file's tables.

    Values as JSON takes them (a tuple is a list, a type JSON has not is a
    TypeError), except the dates and times that TOML has: a mapping read by
    ``tomllib`` (``history.start = 2026-01-01T06:00:00Z``) is read as its file is.
    """
    if isinstance(value, Mapping):
        return {_plain_key(k): _plain_copy(v) for k, v in value.items()}
    if isinstance(value, list | tuple):
        return [_plain_copy(v) for v in value]
    if isinstance(value, date | time) or type(value) in (str, int, float, bool) \
            or value is None:
        return value
    return json.loads(json.dumps(value))


def _plain_key(key: Any) -> Any:
    return key if isinstance(key, str) else next(iter(json.loads(json.dumps({key: 0}))))


def _table(raw: Mapping[str, Any], key: str, required: bool) -> dict[str, Any]:
    value = raw.get(key)
    if value is None:
        if required:
            raise InvalidParameterError(f"The dataset spec lacks its [{key}] table.")
        return {}
    if not isinstance(value, Mapping):
        raise InvalidParameterError(f"{key!r} in the dataset spec must be a table.")
    return dict(value)


def _parse(raw: Mapping[str, Any], base_dir: Path | None, out: Path | None = None
           ) -> DatasetSpec:
    _unknown("", raw, ["dataset", "parameters", "split", "history"])
    ds = _table(raw, "dataset", True)
    params = _table(raw, "parameters", False)
    split_raw = _table(raw, "split", False)
    _unknown("dataset", ds, list(_DATASET_KEYS))
    _unknown("parameters", params, list(_PARAMETER_KEYS))
    _unknown("split", split_raw, sorted(_SPLIT_KEYS))
    if "history" in raw:
        return _parse_with_history(raw, ds, params, split_raw, base_dir, out)
    opt = {**_DATASET_KEYS, **ds}
    common = _common_options(ds)
    seed, name, duration, fs = common["seed"], common["name"], common["duration"], common["fs"]
    per_shard, dtype, compression = common["per_shard"], common["dtype"], common["compression"]
    sampling = _choices("dataset.sampling", opt["sampling"], ("grid", "lhs"))[0]
    if isinstance(opt["sampling"], list):
        raise invalid("dataset.sampling", "'grid' and 'lhs'", opt["sampling"])
    if sampling == "lhs":
        if "count" not in ds:
            raise InvalidParameterError(
                "'dataset.count' (the number of samples) is required with sampling = 'lhs'."
            )
        if "repeats" in ds:
            raise InvalidParameterError(
                "'dataset.repeats' is only used with sampling = 'grid'; set 'dataset.count'."
            )
        count = _int("dataset.count", opt["count"], 1)
        if count > MAX_SAMPLES:
            raise invalid("dataset.count", f"integers in [1, {MAX_SAMPLES:.0e}]", count)
        repeats = 1
    else:
        if "count" in ds:
            raise InvalidParameterError(
                "'dataset.count' is only used with sampling = 'lhs'; a grid has one sample "
                "per point (times 'dataset.repeats')."
            )
        count = 0
        repeats = _int("dataset.repeats", opt["repeats"], 1)
    features = opt["features"]
    if not isinstance(features, bool):
        raise invalid("dataset.features", "true and false", features)

    bearings = _bearings(params.get("bearing", "nu1004"), base_dir)
    fault_types = _choices("parameters.fault_type",
                           params.get("fault_type", [f.value for f in FaultType]),
                           [f.value for f in FaultType])
    rotations = (None,) if "rotation" not in params else _choices(
        "parameters.rotation", params["rotation"], _ROTATIONS)
    model_defaults: dict[str, float] | None = None
    axes: dict[str, _Axis] = {}
    for key, (default, bounds) in _NUMERIC.items():
        if key in params:
            axes[key] = _numeric_axis(f"parameters.{key}", params[key], sampling, bounds,
                                      _ONE_VALUE.get(key, spec_number))
        else:
            if default is None:
                if model_defaults is None:
                    model_defaults = _model_defaults()
                default = model_defaults[key]
            axes[key] = _Axis((default,))
    if rotations != (None,):
        outer = axes["outer_rpm"]
        lows = outer.values if outer.values is not None else (outer.low,)
        if min(lows) < 0:
            raise InvalidParameterError(
                "With 'parameters.rotation' set, 'parameters.outer_rpm' gives speed "
                "magnitudes (>= 0) and the rotation sets the sign; got a negative value."
            )
        _check_rotation_sign(rotations, axes)

    split, group_by = _parse_split(split_raw)
    _check_physics(bearings, fault_types, axes, fs)
    if out is not None:  # from the count alone, before the samples are laid out
        n_planned = count if sampling == "lhs" else _grid_count(
            tuple(bearings), fault_types, rotations, repeats, axes)
        check_new_output(out, n_planned, _n_time(duration, fs), dtype)

    designs = _design(sampling, seed, count, repeats, tuple(bearings), fault_types, rotations,
                      axes)
    n = len(designs)
    if split is not None:
        splits = _assign_splits(designs, split, group_by, seed)
    else:
        splits = [""] * n
    samples = tuple(
        Sample(index=i, shard=i // per_shard, seed=_sample_seed(seed, i), split=splits[i],
               **designs[i])
        for i in range(n)
    )
    _check_samples(samples, bearings, fs, duration)
    return DatasetSpec(
        name=name, seed=seed, sampling=sampling, n_samples=n, duration=duration, fs=fs,
        samples_per_shard=per_shard, dtype=dtype, compression=compression, features=features,
        bearings=bearings, split=split, group_by=group_by, source=dict(raw), _samples=samples,
    )


def _common_options(ds: Mapping[str, Any]) -> dict[str, Any]:
    """Check the ``[dataset]`` keys every spec has: seed, name, length, rate, storage."""
    opt = {**_DATASET_KEYS, **ds}
    if "seed" not in ds:
        raise InvalidParameterError("The dataset spec lacks 'dataset.seed' (the master seed).")
    name = opt["name"]
    if not isinstance(name, str) or not name:
        raise invalid("dataset.name", "non-empty strings", name)
    bad = control_character(name)
    if bad is not None:  # the progress bar and the log show it on one line
        raise InvalidParameterError(f"'dataset.name' = {name!r} holds the control character "
                                    f"{bad}; the name is shown on one line.")
    duration = spec_number("dataset.duration_s", opt["duration_s"], (0.0, math.inf, True, True))
    # the model refuses integrator steps more than 10 times finer than its own rule, which
    # allows at least 1 MHz for every catalogue bearing: refused here, before any work
    fs = spec_number("dataset.fs_hz", opt["fs_hz"], (0.0, _MAX_FS_HZ, True, False))
    if duration * fs < 64:
        raise InvalidParameterError(
            f"'dataset.duration_s' x 'dataset.fs_hz' gives {duration * fs:.0f} samples per "
            "signal; at least 64 are needed."
        )
    _check_signal_size(duration, fs)
    return {
        "seed": _int("dataset.seed", opt["seed"], 0), "name": name, "duration": duration,
        "fs": fs, "per_shard": _int("dataset.samples_per_shard", opt["samples_per_shard"], 1),
        "dtype": _choices("dataset.dtype", opt["dtype"], ("float32", "float64"))[0],
        "compression": _choices("dataset.compression", opt["compression"],
                                ("gzip", "lzf", "none"))[0],
    }


def _parse_with_history(raw: Mapping[str, Any], ds: Mapping[str, Any],
                        params: Mapping[str, Any], split_raw: Mapping[str, Any],
                        base_dir: Path | None, out: Path | None) -> DatasetSpec:
    """Parse a spec with a ``[history]`` table: fixed parameters, assets over time."""
    for key in ("sampling", "count", "repeats"):
        if key in ds:
            raise InvalidParameterError(
                f"'dataset.{key}' is not used with [history]: the history sets the "
                "recordings ('history.count' per asset).")
    if ds.get("features", False):
        raise InvalidParameterError("'dataset.features' is not available with [history].")
    if split_raw:
        raise InvalidParameterError("A history has no [split]: remove the [split] table.")
    for key in ("fault_type", "rotation"):
        if key in params:
            raise InvalidParameterError(
                f"'parameters.{key}' is not used with [history]: give each asset its "
                "'fault_type' in [[history.assets]], and 'outer_rpm' its sign.")
    opt = _common_options(ds)
    bearings = _bearings(params.get("bearing", "nu1004"), base_dir)
    if len(bearings) != 1:
        raise InvalidParameterError("A history simulates one bearing: give one "
                                    "'parameters.bearing'.")
    fixed: dict[str, Any] = {"bearing": next(iter(bearings))}
    model_defaults = _model_defaults()
    for key, (default, bounds) in _NUMERIC.items():
        value = params.get(key, default if default is not None else model_defaults[key])
        if isinstance(value, list | Mapping):
            raise InvalidParameterError(
                f"'parameters.{key}' must be one value with [history]; the history varies "
                "speed and load itself ('history.speed_drift', ...).")
        fixed[key] = _ONE_VALUE.get(key, spec_number)(f"parameters.{key}", value, bounds)
    history_raw = dict(_table(raw, "history", True))
    if isinstance(history_raw.get("start"), date):  # TOML dates: keep the source JSON-safe
        history_raw["start"] = history_raw["start"].isoformat()
        raw = {**raw, "history": history_raw}
    history = parse_history(history_raw, fixed)
    faults = sorted({a.fault_type for a in history.assets})
    widest = max((max(a.width_start_mm, a.width_end_mm) for a in history.assets), default=0.0)
    axes = {key: _Axis((fixed[key],)) for key in _NUMERIC}
    axes["fault_size_mm"] = _Axis((widest or fixed["fault_size_mm"],))
    _check_physics(bearings, faults, axes, opt["fs"])
    if out is not None:  # one recording per asset and time: before they are laid out
        check_new_output(out, history.count * len(history.assets),
                         _n_time(opt["duration"], opt["fs"]), opt["dtype"])
    designs = history_designs(history, {k: v for k, v in fixed.items()
                                        if k not in _DEFECT_ONLY}, opt["seed"])
    per_shard = opt["per_shard"]
    samples = tuple(
        Sample(index=i, shard=i // per_shard, seed=_sample_seed(opt["seed"], i), **row)
        for i, row in enumerate(designs))
    _check_samples(samples, bearings, opt["fs"], opt["duration"])
    return DatasetSpec(
        name=opt["name"], seed=opt["seed"], sampling="history", n_samples=len(samples),
        duration=opt["duration"], fs=opt["fs"], samples_per_shard=per_shard,
        dtype=opt["dtype"], compression=opt["compression"], features=False,
        bearings=bearings, split=None, group_by=(), source=dict(raw), _samples=samples,
        history=history,
    )

def _parse_split(split_raw: Mapping[str, Any]
                 ) -> tuple[dict[str, float] | None, tuple[str, ...]]:
    if not split_raw:
        return None, ()
    fractions = {}
    for key in SPLITS:
        fractions[key] = spec_number(f"split.{key}", split_raw.get(key, 0.0),
                                 (0.0, 1.0, False, False))
    total = sum(fractions.values())
    if not math.isclose(total, 1.0, abs_tol=1e-9):
        raise InvalidParameterError(
            f"The fractions 'split.train', 'split.validation' and 'split.test' must add up "
            f"to 1, but add up to {total!r}."  # repr: 1.0000001 is not shown as '1'
        )
    group_by = split_raw.get("group_by", list(GROUPABLE))
    if not isinstance(group_by, list) or not group_by:
        raise invalid("split.group_by", "non-empty lists of label columns", group_by)
    for i, col in enumerate(group_by):
        if col not in GROUPABLE:
            raise invalid(f"split.group_by[{i}]", ", ".join(repr(g) for g in GROUPABLE), col)
    return fractions, tuple(dict.fromkeys(group_by))


def _extremes(axis: _Axis) -> tuple[float, float]:
    if axis.values is not None:
        return min(axis.values), max(axis.values)
    return axis.low, axis.high


def _check_signal_size(duration: float, fs: float) -> None:
    """Refuse a signal that cannot be held in memory, with its size, before any work.

    A sample is simulated whole (:func:`cmtool.model.simulate`, in memory) and
    written to its shard in one piece, so the model's result must fit in its
    bound: :func:`cmtool._validation.memory_shortfall` says when it does not.
    """
    from ..model._limits import result_bytes

    n_time = duration * fs  # a float: inf when the product overflows
    shortfall = memory_shortfall(result_bytes(n_time))
    if shortfall is not None:
        raise InvalidParameterError(
            f"'dataset.duration_s' = {duration:g} s at 'dataset.fs_hz' = {fs:g} Hz gives "
            f"{n_time:.3g} time samples per signal: simulating one sample needs {shortfall}; "
            "shorten the signals or lower the sample rate."
        )


def estimated_bytes(spec: DatasetSpec, n_samples: int | None = None) -> int:
    """Bytes of signals that ``n_samples`` (default all) samples of ``spec`` store, uncompressed."""
    n = spec.n_samples if n_samples is None else n_samples
    return signal_bytes(n, spec.n_time, spec.dtype)


def _check_physics(bearings: Mapping[str, BearingGeometry], fault_types: Sequence[str],
                   axes: Mapping[str, _Axis], fs: float) -> None:
    """Reject what no sample could simulate: the checks that need several keys."""
    _, f_res = _extremes(axes["resonance_hz"])
    if fs < _NYQUIST_MARGIN * f_res:
        raise InvalidParameterError(
            f"'dataset.fs_hz' = {fs:g} Hz is too low for a transfer-path resonance of "
            f"{f_res:g} Hz ('parameters.resonance_hz'); it must be at least "
            f"{_NYQUIST_MARGIN:g} times the highest resonance ({_NYQUIST_MARGIN * f_res:g} Hz)."
        )
    faulty = [f for f in fault_types if f != FaultType.NONE]
    if faulty:
        _, width_mm = _extremes(axes["fault_size_mm"])
        for label, b in bearings.items():
            limit = b.max_defect_width * 1e3
            if width_mm >= limit:
                raise InvalidParameterError(
                    f"Impossible defect geometry: 'parameters.fault_size_mm' reaches "
                    f"{width_mm:g} mm, but on bearing {label!r} a defect must be narrower "
                    f"than {limit:.4g} mm (the rolling-element diameter and the element "
                    "pitch on the inner raceway)."
                )
    inner_lo, inner_hi = _extremes(axes["inner_rpm"])
    outer_lo, outer_hi = _extremes(axes["outer_rpm"])
    if inner_lo == inner_hi == 0 and outer_lo == outer_hi == 0:
        raise InvalidParameterError(
            "'parameters.inner_rpm' and 'parameters.outer_rpm' are both 0: a stationary "
            "bearing gives no fault signal."
        )


def _check_rotation_sign(rotations: tuple[str | None, ...], axes: Mapping[str, _Axis]) -> None:
    """Refuse a co- or counter-rotation that a speed level of 0 cannot have.

    The rotation sets the sign of ``outer_rpm`` relative to ``inner_rpm``: at
    ``outer_rpm = 0`` there is no sign to set (the sample would be a stationary
    outer race), and at ``inner_rpm = 0`` no sign to follow (a stationary inner
    race, whichever sense was asked for). A continuous Latin-hypercube range
    draws exactly 0 with probability nil, so only levels are checked.
    """
    asked = [r for r in rotations
             if r in (RotationSense.CO_ROTATION, RotationSense.COUNTER_ROTATION)]
    if not asked:
        return
    for key, stands in (("outer_rpm", "a stationary outer race: give it as rotation = "
                         "'stationary outer race'"),
                        ("inner_rpm", "a stationary inner race, which 'rotation' cannot ask for: "
                         "give signed speeds without 'rotation'")):
        levels = axes[key].values
        if levels is not None and 0.0 in levels:
            raise InvalidParameterError(
                f"'parameters.rotation' = {asked[0]!r} sets the sign of 'parameters.outer_rpm' "
                f"relative to 'parameters.inner_rpm', but 'parameters.{key}' has a level of 0, "
                f"where the sense is undefined ({stands})."
            )


def _grid_levels(fault: str, rotation: str | None, axes: Mapping[str, _Axis]
                 ) -> list[tuple[float, ...]]:
    """Levels of each numeric parameter at one bearing, fault type and rotation of a grid."""
    levels = []
    for key in _NUMERIC:
        if fault == FaultType.NONE and key in _DEFECT_ONLY:
            levels.append((0.0,))
        elif rotation == RotationSense.STATIONARY_OUTER and key == "outer_rpm":
            levels.append((0.0,))
        else:
            levels.append(axes[key].grid())
    return levels


def _check_grid_size(bearings: tuple[str, ...], fault_types: tuple[str, ...],
                     rotations: tuple[str | None, ...], repeats: int,
                     axes: Mapping[str, _Axis]) -> None:
    size = len(bearings) * len(fault_types) * len(rotations) * repeats * math.prod(
        len(axes[key].grid()) for key in _NUMERIC)
    if size > MAX_SAMPLES:  # the size exact: 1002001 in 3 digits read '1e+06, more than 1e+06'
        raise InvalidParameterError(
            f"The grid of the dataset spec has up to {size} samples, more than "
            f"{MAX_SAMPLES:.0e}; use fewer levels or sampling = 'lhs'."
        )


def _grid_count(bearings: tuple[str, ...], fault_types: tuple[str, ...],
                rotations: tuple[str | None, ...], repeats: int,
                axes: Mapping[str, _Axis]) -> int:
    """Return the number of samples :func:`_design` lays out for a grid, without laying them out.

    :func:`_design` keeps each distinct row once (times ``repeats``). Rows of
    different bearings or fault types differ; within one, the rotations change
    only ``outer_rpm``, by the sign of ``inner_rpm``, so the distinct rows are
    the product of the distinct levels of the other parameters times the
    distinct (``inner_rpm``, ``outer_rpm``) pairs over all rotations.
    """
    _check_grid_size(bearings, fault_types, rotations, repeats, axes)
    keys = list(_NUMERIC)
    i_inner, i_outer = keys.index("inner_rpm"), keys.index("outer_rpm")
    total = 0
    for fault in fault_types:
        per_rotation = [_grid_levels(fault, r, axes) for r in rotations]
        others = math.prod(len(set(lv)) for k, lv in enumerate(per_rotation[0])
                           if k not in (i_inner, i_outer))
        inner = set(per_rotation[0][i_inner])
        pairs = 0
        for sign, n_inner in ((1.0, sum(1 for v in inner if v >= 0)),
                              (-1.0, sum(1 for v in inner if v < 0))):
            if not n_inner:
                continue
            outer: set[float] = set()
            for rotation, levels in zip(rotations, per_rotation, strict=True):
                for value in levels[i_outer]:
                    row = {"inner_rpm": sign, "outer_rpm": value}
                    _apply_rotation(row, rotation)
                    outer.add(row["outer_rpm"])
            pairs += n_inner * len(outer)
        total += others * pairs
    return len(bearings) * total * repeats


def _design(sampling: str, seed: int, count: int, repeats: int, bearings: tuple[str, ...],
            fault_types: tuple[str, ...], rotations: tuple[str | None, ...],
            axes: Mapping[str, _Axis]) -> list[dict[str, Any]]:
    """Return the physical parameters of every sample, in index order."""
    numeric = list(_NUMERIC)
    rows: list[dict[str, Any]] = []
    if sampling == "grid":
        _check_grid_size(bearings, fault_types, rotations, repeats, axes)
        seen = set()
        for bearing, fault, rotation in itertools.product(bearings, fault_types, rotations):
            levels = _grid_levels(fault, rotation, axes)
            for point in itertools.product(*levels):
                values = dict(zip(numeric, point, strict=True))
                _apply_rotation(values, rotation)
                row = {"bearing": bearing, "fault_type": fault, **values}
                identity = tuple(row.values())
                if identity in seen:  # e.g. healthy samples of every defect size
                    continue
                seen.add(identity)
                rows.extend(dict(row) for _ in range(repeats))
        return rows
    # Latin hypercube: each dimension cut in `count` strata, one draw per stratum,
    # strata matched at random across dimensions.
    rng = np.random.default_rng(np.random.SeedSequence([seed, _DESIGN_STREAM]))
    categorical = {"bearing": bearings, "fault_type": fault_types, "rotation": rotations}
    n_dims = len(categorical) + len(numeric)
    u = (rng.permuted(np.tile(np.arange(count), (n_dims, 1)), axis=1)
         + rng.random((n_dims, count))) / count
    cols: dict[str, Any] = {}
    for d, (key, choices) in enumerate(categorical.items()):
        idx = np.minimum((u[d] * len(choices)).astype(np.int64), len(choices) - 1)
        cols[key] = [choices[i] for i in idx]
    for d, key in enumerate(numeric, start=len(categorical)):
        cols[key] = axes[key].draw(u[d])
    for i in range(count):
        values = {key: float(cols[key][i]) for key in numeric}
        fault = cols["fault_type"][i]
        if fault == FaultType.NONE:
            values.update(dict.fromkeys(_DEFECT_ONLY, 0.0))
        _apply_rotation(values, cols["rotation"][i])
        rows.append({"bearing": cols["bearing"][i], "fault_type": fault, **values})
    return rows


def _apply_rotation(values: dict[str, float], rotation: str | None) -> None:
    if rotation is None:
        return
    sign = 1.0 if values["inner_rpm"] >= 0 else -1.0
    if rotation == RotationSense.STATIONARY_OUTER:
        values["outer_rpm"] = 0.0
    elif rotation == RotationSense.CO_ROTATION:
        values["outer_rpm"] = sign * abs(values["outer_rpm"])
    else:
        values["outer_rpm"] = -sign * abs(values["outer_rpm"])


def _assign_splits(designs: Sequence[Mapping[str, Any]], fractions: Mapping[str, float],
                   group_by: Sequence[str], seed: int) -> list[str]:
    """Give whole groups of equal ``group_by`` values to one split each.

    Groups are taken in a seeded random order, and each goes to the split that
    is furthest below its share of the samples, so the sample counts follow the
    fractions as closely as whole groups allow.
    """
    def key_of(row: Mapping[str, Any]) -> tuple:
        return tuple(_rotation_of(row) if col == "rotation" else row[col] for col in group_by)

    groups: dict[tuple, list[int]] = {}
    for i, row in enumerate(designs):
        groups.setdefault(key_of(row), []).append(i)
    keys = list(groups)
    rng = np.random.default_rng(np.random.SeedSequence([seed, _SPLIT_STREAM]))
    order = rng.permutation(len(keys))
    names = [s for s in SPLITS if fractions[s] > 0]
    assigned = dict.fromkeys(names, 0)
    out = [""] * len(designs)
    n = len(designs)
    for k in order:
        members = groups[keys[int(k)]]
        # Largest deficit first; a split with no group yet wins ties.
        best = max(names, key=lambda s: (fractions[s] * n - assigned[s], -assigned[s]))
        assigned[best] += len(members)
        for i in members:
            out[i] = best
    return out


def _rotation_of(row: Mapping[str, Any]) -> str:
    return OperatingCondition.from_rpm(row["inner_rpm"], row["outer_rpm"]).rotation.value


def _check_samples(samples: Sequence[Sample], bearings: Mapping[str, BearingGeometry],
                   fs: float, duration: float) -> None:
    """Build every sample's model inputs, so a bad one fails before any work.

    The model's rule for the sample rate (it must resolve ``max_harmonic``
    harmonics of the fault line) is checked here too, naming the spec key.
    """
    from ..model import minimum_sample_rate
    from ._simulate import model_inputs

    worst: tuple[float, Sample] | None = None
    needs: dict[tuple, float] = {}  # model inputs are checked once per distinct combination
    for s in samples:
        inputs = (s.bearing, s.fault_type, s.fault_size_mm, s.fault_depth_mm,
                  s.fault_position_deg, s.inner_rpm, s.outer_rpm, s.load_n, s.slip,
                  s.resonance_hz, s.resonance_damping, s.snr_db)
        need = needs.get(inputs)
        if need is None:  # the first sample of these inputs: the one an error names
            try:
                condition, defect, params = model_inputs(s, bearings[s.bearing], duration)
            except InvalidParameterError as exc:
                raise InvalidParameterError(
                    f"Sample {s.index} of the dataset spec cannot be simulated "
                    f"(parameters {_describe(s)}): {exc}"
                ) from None
            need = needs[inputs] = minimum_sample_rate(bearings[s.bearing], condition, defect,
                                                       params=params)
        if need > 0 and (worst is None or need > worst[0]):
            worst = (need, s)
    if worst is not None and fs <= worst[0]:
        need, s = worst
        raise InvalidParameterError(
            f"'dataset.fs_hz' = {fs:g} Hz is too low: the model needs more than "
            f"{need:.6g} Hz to resolve the fault-line harmonics of sample {s.index} "
            f"({_describe(s)})."
        )


def _describe(s: Sample) -> str:
    return (f"bearing={s.bearing}, fault_type={s.fault_type}, "
            f"fault_size_mm={s.fault_size_mm:g}, fault_depth_mm={s.fault_depth_mm:g}, "
            f"inner_rpm={s.inner_rpm:g}, outer_rpm={s.outer_rpm:g}, load_n={s.load_n:g}, "
            f"slip={s.slip:g}, resonance_hz={s.resonance_hz:g}")

