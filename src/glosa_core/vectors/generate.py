"""The conformance vectors, generated from glosa_core (pure: no clock, no I/O).

:func:`build_vector_files` returns one :class:`~glosa_core.vectors.model.VectorFile` per
area. Each area's cases and output fields live in its own module of
:mod:`glosa_core.vectors.families` (``timemark``, ``geometry``, ``lanematch``, ``rlvw``,
``glosa``, ``scenarios``). Each case's ``expected`` is glosa_core's own output for its inputs
(:func:`~glosa_core.vectors.reference.evaluate_case`); which cases exist, and which of
them must be refused, is written there by hand, row by row of the documented tables, so a
change of behaviour shows up as a changed vector file (or as a failing generation, for a
case declared as refused that is no longer refused, or the reverse). The tolerances are
in :mod:`glosa_core.vectors.tolerances`.
"""

from __future__ import annotations

from typing import Final

import numpy as np
import pyproj

from glosa_core.errors import InvalidInputError
from glosa_core.mapdata import MapData
from glosa_core.spat import Spat
from glosa_core.vectors.families import geometry, glosa, lanematch, rlvw, scenarios, timemark
from glosa_core.vectors.families._common import ERROR_FIELD, Builder
from glosa_core.vectors.families.maps import synthetic_geometry
from glosa_core.vectors.model import VECTOR_FORMAT_VERSION, FieldSpec, Provenance, VectorFile
from glosa_core.vectors.tolerances import (
    ANGLE_ATOL_DEG,
    ENU_ATOL_M,
    LATLON_ATOL_DEG,
    LENGTH_ATOL_M,
    OFFSET_ATOL_M,
    PROBABILITY_ATOL,
    SPEED_ATOL_MPS,
    TIME_ATOL_S,
    UNIX_TIME_ATOL_S,
)

__all__ = [
    "ANGLE_ATOL_DEG",
    "AREAS",
    "ENU_ATOL_M",
    "LATLON_ATOL_DEG",
    "LENGTH_ATOL_M",
    "OFFSET_ATOL_M",
    "PROBABILITY_ATOL",
    "SPEED_ATOL_MPS",
    "TIME_ATOL_S",
    "UNIX_TIME_ATOL_S",
    "build_vector_files",
    "synthetic_geometry",
]

AREAS: Final = ("timemark", "geometry", "lanematch", "rlvw", "glosa", "scenarios")

_FIELDS: Final[dict[str, dict[str, FieldSpec]]] = {
    "timemark": timemark.FIELDS,
    "geometry": geometry.FIELDS,
    "lanematch": lanematch.FIELDS,
    "rlvw": rlvw.FIELDS,
    "glosa": glosa.FIELDS,
    "scenarios": scenarios.FIELDS,
}


def _provenance(generated_on: str, editions: tuple[str, ...]) -> Provenance:
    from glosa_core import __version__

    return Provenance(
        format_version=VECTOR_FORMAT_VERSION,
        glosa_core_version=__version__,
        numpy_version=np.__version__,
        pyproj_version=pyproj.__version__,
        proj_version=pyproj.proj_version_str,
        j2735_editions=editions,
        generated_on=generated_on,
    )


Captures = tuple[MapData, Spat, float]
"""The shipped 12110 MAP, the 12111 SPaT and its receive time (UNIX s)."""


def build_vector_files(
    *, generated_on: str, example_map: MapData, captures: Captures | None = None
) -> tuple[VectorFile, ...]:
    """The conformance vectors, one file per area (in :data:`AREAS` order).

    Parameters
    ----------
    generated_on : str
        The generation date for the provenance header (ISO 8601, e.g. ``"2026-12-12"``),
        passed in by the caller: the generator reads no clock.
    example_map : MapData
        The built-in example MAP (``glosa_core/data/example_map.jer.json`` read with
        :func:`~glosa_core.readers.read_map`); its first intersection is matched against.
    captures : (MapData, Spat, float), optional
        The shipped 12110 MAP and 12111 SPaT captures with the SPaT's receive time
        (``vectors export --samples DIR`` reads them): adds the scenario case built from
        them, with their values embedded. Without them that case is left out.

    Returns
    -------
    tuple of VectorFile

    Raises
    ------
    InvalidInputError
        If a case declared as refused is accepted by glosa_core, or the reverse.

    Examples
    --------
    >>> from glosa_core.vectors.io import read_example_map
    >>> files = build_vector_files(generated_on="2026-12-12", example_map=read_example_map())
    >>> [f.file_name for f in files]  # doctest: +NORMALIZE_WHITESPACE
    ['timemark.v1.json', 'geometry.v1.json', 'lanematch.v1.json', 'rlvw.v1.json',
     'glosa.v1.json', 'scenarios.v1.json']
    """
    if not isinstance(example_map, MapData):
        raise InvalidInputError("example_map", "a MapData", example_map)
    if not isinstance(generated_on, str) or not generated_on:
        raise InvalidInputError("generated_on", "a non-empty date string", generated_on)
    example = example_map.intersections[0]
    both = ("2016", "2023")
    builders = {area: Builder(area=area) for area in AREAS}
    timemark.build(builders["timemark"])
    geometry.build(builders["geometry"])
    lanematch.build(builders["lanematch"], example)
    rlvw.build(builders["rlvw"])
    glosa.build(builders["glosa"])
    scenarios.build(builders["scenarios"])
    if captures is not None:
        scenarios.build_captures(builders["scenarios"], *captures)
    return tuple(
        VectorFile(
            area=area,
            provenance=_provenance(generated_on, both),
            fields={"error": ERROR_FIELD, **_FIELDS[area]},
            maps=dict(builders[area].maps),
            cases=tuple(builders[area].cases),
        )
        for area in AREAS
    )
