"""J2735 BIT STRINGs as IntFlag (private)."""

from __future__ import annotations

import enum
from typing import Self

from glosa_core.errors import InvalidInputError

__all__ = ["BitString"]


class BitString(enum.IntFlag):
    """A J2735 BIT STRING; named bit n has value 1 << n."""

    @classmethod
    def nbits(cls) -> int:
        return max(m.value for m in cls).bit_length()

    @classmethod
    def from_bits(cls, bits: str) -> Self:
        """Build from a 0/1 string, first character = bit 0 (asn1c XER form).

        Bits beyond the named ones (padding, reserved) are ignored.
        """
        if not bits or any(c not in "01" for c in bits):
            raise InvalidInputError("bits", "a non-empty string of 0 and 1", bits)
        value = 0
        for n, c in enumerate(bits[: cls.nbits()]):
            if c == "1":
                value |= 1 << n
        return cls(value)

    def to_bits(self) -> str:
        """The 0/1 string of the named bits, bit 0 first."""
        return "".join("1" if self.value >> n & 1 else "0" for n in range(self.nbits()))
