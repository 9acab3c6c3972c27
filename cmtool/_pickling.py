"""Pickle and deep-copy support for the read-only mappings of cmtool's frozen objects.

A :class:`~cmtool.Recording`, a diagnosis or a trend keeps its mappings read-only
(``types.MappingProxyType``), which neither :mod:`pickle` nor :func:`copy.deepcopy`
can reduce on its own; a monitoring service sends these objects to process pools.
Registering the reduction here makes every such object picklable; unpickled, each
mapping is read-only again.
"""

import copyreg
from types import MappingProxyType
from typing import Any


def _read_only(mapping: dict[Any, Any]) -> MappingProxyType[Any, Any]:
    return MappingProxyType(mapping)


def _reduce(mapping: MappingProxyType[Any, Any]) -> tuple[Any, tuple[dict[Any, Any]]]:
    return _read_only, (dict(mapping),)


copyreg.pickle(MappingProxyType, _reduce)
