"""What every family module uses: the case builder, field specs, phase codes (pure)."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Final, final

from glosa_core.errors import InvalidInputError
from glosa_core.vectors.model import ERROR_INVALID_INPUT, FieldSpec, JsonObject, VectorCase
from glosa_core.vectors.reference import CompiledMaps, evaluate_case
from glosa_core.vectors.tolerances import tolerance_for

__all__ = ["ERROR_FIELD", "GREEN", "RED", "YELLOW", "Builder", "field_spec"]

GREEN: Final = 6  # protected-Movement-Allowed
YELLOW: Final = 8  # protected-clearance
RED: Final = 3  # stop-And-Remain


def field_spec(unit: str, description: str, *, minus_one: bool = True) -> FieldSpec:
    """An output field; "not applicable" is ``-1`` unless ``minus_one`` is false (``null``)."""
    return FieldSpec(unit=unit, description=description, not_applicable=-1 if minus_one else None)


ERROR_FIELD: Final = FieldSpec(
    unit="-", description='"invalid-input" where the function must refuse the inputs'
)


@final
@dataclass(slots=True, kw_only=True)
class Builder:
    """Collects the cases of one area (a local accumulator, never shared)."""

    area: str
    maps: JsonObject = field(default_factory=dict)
    cases: list[VectorCase] = field(default_factory=list)
    cache: CompiledMaps = field(default_factory=dict)

    def add(
        self, name: str, description: str, function: str, inputs: JsonObject, *, error: bool = False
    ) -> None:
        """Add case ``<area>.<function>.<name>``; its ``expected`` is glosa_core's output.

        Raises
        ------
        InvalidInputError
            If glosa_core refuses inputs declared accepted (``error`` false), or the reverse.
        """
        case_id = f"{self.area}.{function}.{name}"
        expected = evaluate_case(function, inputs, self.maps, self.cache)
        refused = expected.get("error") == ERROR_INVALID_INPUT
        if refused != error:  # the case list and the library disagree: say so loudly
            raise InvalidInputError(case_id, "refused" if error else "accepted", inputs)
        tolerance = {k: tolerance_for(function, k) for k in expected}
        self.cases.append(
            VectorCase(
                id=case_id,
                description=description,
                function=function,
                inputs=inputs,
                expected=expected,
                tolerance=tolerance,
            )
        )
