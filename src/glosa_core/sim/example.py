"""The built-in example intersection, read from package data like any real MAP."""

from __future__ import annotations

import functools
from importlib import resources

from glosa_core.geometry import CompiledIntersection, compile_intersection
from glosa_core.mapdata import MapData
from glosa_core.readers import read_map

__all__ = ["EXAMPLE_LANE_ID", "EXAMPLE_MAP_RESOURCE", "example_intersection", "example_map"]

EXAMPLE_MAP_RESOURCE = "example_map.jer.json"
EXAMPLE_LANE_ID = 1  # eastbound ingress on the west leg, signal group 2


def example_map() -> MapData:
    """The example MAP (``glosa_core/data/example_map.jer.json``), through ``read_map``.

    >>> example_map().intersections[0].id.id
    1001
    """
    text = resources.files("glosa_core.data").joinpath(EXAMPLE_MAP_RESOURCE).read_bytes()
    return read_map(text)


@functools.cache
def example_intersection() -> CompiledIntersection:
    """The example intersection compiled once (an explicit, value-keyed cache)."""
    return compile_intersection(example_map().intersections[0])
