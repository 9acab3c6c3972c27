"""Frozen objects that stay frozen when pickled or deep-copied.

A :class:`~cmtool.Recording`, a diagnosis or a trend keeps its mappings read-only.
``types.MappingProxyType`` does that but can be neither pickled nor deep-copied, and a
monitoring service sends these objects to process pools. Registering a reduction for
``mappingproxy`` would change it for every library in the process; this class keeps
the change to cmtool's own objects. Likewise numpy pickles an array without its
read-only flag: :class:`ReadOnlyArrays` gives a frozen dataclass's arrays theirs back.

A frozen result is a value: it equals its pickled or deep-copied copy. Python's own
``==`` does not give that for a field that is NaN (a line not tested, an indicator not
measured), since NaN equals nothing, nor for an array, whose ``==`` is elementwise:
:func:`same_value` compares as a value, NaN equal to NaN, and :class:`FrozenValue` gives
a frozen dataclass that equality (and a hash to match, unless it holds an array).
"""

from __future__ import annotations

import dataclasses
from collections.abc import Iterable, Iterator, Mapping
from typing import Any, TypeVar

import numpy as np

__all__ = ["FrozenMapping", "FrozenValue", "ReadOnlyArrays", "deep_frozen", "same_value",
           "thawed", "value_hash"]

K = TypeVar("K")
V = TypeVar("V")


class FrozenMapping(Mapping[K, V]):
    """A read-only copy of a mapping (equal to a ``dict`` of the same items).

    Examples
    --------
    >>> import pickle
    >>> m = FrozenMapping({"site": "a"})
    >>> m == {"site": "a"}, pickle.loads(pickle.dumps(m)) == m
    (True, True)
    >>> m["site"] = "b"
    Traceback (most recent call last):
    ...
    TypeError: 'FrozenMapping' object does not support item assignment

    It compares as a value (:func:`same_value`: a NaN equals a NaN), and is
    hashable when its values are.
    """

    __slots__ = ("_items",)

    def __init__(self, items: Mapping[K, V] | Iterable[tuple[K, V]] = ()) -> None:
        self._items: dict[K, V] = dict(items)

    def __getitem__(self, key: K) -> V:
        return self._items[key]

    def __iter__(self) -> Iterator[K]:
        return iter(self._items)

    def __len__(self) -> int:
        return len(self._items)

    def __repr__(self) -> str:
        return f"{type(self).__name__}({self._items!r})"

    def __reduce__(self) -> tuple[Any, tuple[dict[K, V]]]:
        return type(self), (self._items,)

    def __eq__(self, other: object) -> bool:
        if not isinstance(other, Mapping):
            return NotImplemented
        return same_value(self, other)

    def __hash__(self) -> int:
        return value_hash(self)


_NAN = object()  # what a NaN hashes as: hash(float("nan")) differs from one NaN to another


def _is_nan(value: Any) -> bool:
    return isinstance(value, float) and value != value


def same_value(a: Any, b: Any) -> bool:
    """Whether ``a`` and ``b`` are the same value: ``==``, but NaN equals NaN, arrays whole.

    Mappings compare by their items, tuples and lists item by item, arrays by
    shape and elements (NaN equal to NaN) and dataclasses field by field;
    anything else by ``==``.

    Examples
    --------
    >>> nan = float("nan")
    >>> same_value({"snr": nan}, {"snr": float("nan")}), same_value((1.0, nan), (1.0, 2.0))
    (True, False)
    """
    if a is b:
        return True
    if isinstance(a, np.ndarray) or isinstance(b, np.ndarray):
        if not (isinstance(a, np.ndarray) and isinstance(b, np.ndarray)) \
                or a.shape != b.shape or a.dtype != b.dtype:
            return False
        try:
            return bool(np.array_equal(a, b, equal_nan=True))
        except TypeError:  # a dtype without NaN
            return bool(np.array_equal(a, b))
    if isinstance(a, Mapping) or isinstance(b, Mapping):
        return (isinstance(a, Mapping) and isinstance(b, Mapping) and a.keys() == b.keys()
                and all(same_value(a[k], b[k]) for k in a))
    if type(a) is not type(b):
        return bool(a == b)
    if isinstance(a, tuple | list):
        return len(a) == len(b) and all(same_value(x, y) for x, y in zip(a, b, strict=True))
    if dataclasses.is_dataclass(a) and not isinstance(a, type):
        return all(same_value(getattr(a, f.name), getattr(b, f.name))
                   for f in dataclasses.fields(a))
    if _is_nan(a):
        return _is_nan(b)
    return bool(a == b)


def value_hash(value: Any) -> int:
    """Hash of ``value`` that agrees with :func:`same_value` (TypeError for an array)."""
    if _is_nan(value):
        return hash(_NAN)
    if isinstance(value, np.ndarray):
        raise TypeError("unhashable type: 'numpy.ndarray'")
    if isinstance(value, Mapping):
        return hash(frozenset((k, value_hash(v)) for k, v in value.items()))
    if isinstance(value, tuple | list):
        return hash(tuple(value_hash(v) for v in value))
    return hash(value)


class FrozenValue:
    """Base of a frozen dataclass (``eq=False``) that compares as a value.

    Equal (:func:`same_value`) to an object of its type with the same fields,
    such as its pickled copy, also where a field is NaN; hashable when its
    fields are (a class holding arrays sets ``__hash__ = None``).
    """

    __slots__ = ()

    def __eq__(self, other: object) -> bool:
        if type(other) is not type(self):
            return NotImplemented
        return all(same_value(getattr(self, f.name), getattr(other, f.name))
                   for f in dataclasses.fields(self))  # type: ignore[arg-type]

    def __hash__(self) -> int:
        return hash((type(self).__name__, *(value_hash(getattr(self, f.name))
                                            for f in dataclasses.fields(self))))  # type: ignore[arg-type]


def deep_frozen(value: Any) -> Any:
    """Return ``value`` with every mapping in it a FrozenMapping and every list a tuple."""
    if isinstance(value, Mapping):
        return FrozenMapping({k: deep_frozen(v) for k, v in value.items()})
    if isinstance(value, tuple | list):
        return tuple(deep_frozen(v) for v in value)
    return value


def thawed(value: Any) -> Any:
    """Return :func:`deep_frozen`'s ``value`` as JSON values: dicts and lists again."""
    if isinstance(value, Mapping):
        return {k: thawed(v) for k, v in value.items()}
    if isinstance(value, tuple | list):
        return [thawed(v) for v in value]
    return value


class ReadOnlyArrays:
    """Base of a frozen dataclass whose arrays are read-only: its copies keep them so.

    An unpickled or deep-copied object (what a process pool returns) would
    otherwise hold writeable arrays, which its constructor's checks no longer
    guard: the times of a speed profile could be made to run backwards. Arrays
    held directly, or in a tuple, list or mapping field, are frozen again.

    Examples
    --------
    >>> import copy, pickle
    >>> from cmtool import SpeedProfile
    >>> p = SpeedProfile.from_rpm([0.0, 1.0], [600.0, 900.0])
    >>> pickle.loads(pickle.dumps(p)).times.flags.writeable
    False
    >>> copy.deepcopy(p).times.flags.writeable
    False
    """

    __slots__ = ()

    def __copy__(self) -> Any:
        return self  # frozen: a shallow copy may be the object itself, as for a tuple

    def __reduce__(self) -> tuple[Any, tuple[type, dict[str, Any]]]:
        state = {f.name: getattr(self, f.name) for f in dataclasses.fields(self)}  # type: ignore[arg-type]
        return _rebuild, (type(self), state)


def _rebuild(cls: type, state: dict[str, Any]) -> Any:
    # as pickle restores an object: its state set, the constructor not run again
    obj = cls.__new__(cls)
    for name, value in state.items():
        _freeze(value)
        object.__setattr__(obj, name, value)
    return obj


def _freeze(value: Any) -> None:
    if isinstance(value, np.ndarray):
        value.setflags(write=False)
    elif isinstance(value, Mapping):
        for item in value.values():
            _freeze(item)
    elif isinstance(value, tuple | list):
        for item in value:
            _freeze(item)
