"""The J2735 edition a message was produced under.

Two editions send the same bytes for a TimeMark but mean different things by some of its
values (see ``docs/conventions.md``), so every function whose result depends on the edition
takes it as an explicit keyword argument. :data:`DEFAULT_EDITION` is the default where a
default is offered (readers, the application layer): J2735-2016, because the deployed
roadside units in the samples and in the field follow it, and because ISO TS 19091 and the
ETSI SPATEM/MAPEM use its semantics.
"""

from __future__ import annotations

import enum
from typing import Final

__all__ = ["DEFAULT_EDITION", "J2735Edition"]


@enum.unique
class J2735Edition(enum.Enum):
    """The SAE J2735 edition whose value semantics apply.

    ``J2735_2016`` also stands for ISO TS 19091 and ETSI (MAPEM/SPATEM), which share its
    TimeMark semantics. ``J2735_2023`` also stands for the 2024 edition.
    """

    J2735_2016 = "2016"
    J2735_2023 = "2023"


DEFAULT_EDITION: Final = J2735Edition.J2735_2016
