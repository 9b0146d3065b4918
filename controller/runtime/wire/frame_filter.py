"""candump's frame filters, shared by the controller (which applies them) and its clients.

A filter is what candump takes after the interface name: terms ``id:mask`` (a frame passes when
``frame_id & mask == id & mask``), ``id~mask`` (when it does not) and a bare ``id`` (``id:7FF``),
in hex, separated by commas or spaces and OR-ed; an empty filter passes every frame. The text
comes from outside (a client's ``monitor_frames``), so its length, the number of terms and each
number are bounded and a refusal names the term and shows how to write one.
"""

from __future__ import annotations

from dataclasses import dataclass

#: Characters of one filter text (candump's own line of a dozen terms fits many times over).
MAX_FILTER_TEXT = 256
#: Terms of one filter (candump allows a few dozen per socket).
MAX_TERMS = 32
#: The largest CAN identifier or mask: 29 bits (an extended frame's identifier).
MAX_CAN_ID = 0x1FFFFFFF
#: Frames of one monitor batch a client may ask for (a tall terminal's screenful, with room).
MAX_ROWS = 500


@dataclass(frozen=True)
class FrameFilter:
    """Parsed candump filter terms ``(id, mask, inverted)``; none passes every frame."""

    terms: tuple[tuple[int, int, bool], ...] = ()

    @classmethod
    def parse(cls, text: str) -> "FrameFilter":
        """The filter written in ``text``; ValueError naming the term (1-based) that is wrong."""
        if len(text) > MAX_FILTER_TEXT:
            raise ValueError(f"the filter is {len(text)} characters long; at most {MAX_FILTER_TEXT} are allowed")
        raws = [t.strip() for t in text.replace(" ", ",").split(",")]
        raws = [r for r in raws if r]
        if len(raws) > MAX_TERMS:
            raise ValueError(f"the filter has {len(raws)} terms; at most {MAX_TERMS} are allowed")
        terms = []
        for i, raw in enumerate(raws):
            invert = "~" in raw
            can_id, _, mask = raw.replace("~", ":", 1).partition(":")
            try:
                values = (int(can_id, 16), int(mask, 16) if mask else 0x7FF)
            except ValueError:
                raise ValueError(f"filter term {i + 1} {raw!r}: write hex CAN ids as id, id:mask or id~mask "
                                 "(e.g. 181:7FF, 080~7FF)") from None
            if not all(0 <= v <= MAX_CAN_ID for v in values):
                raise ValueError(f"filter term {i + 1} {raw!r}: ids and masks are 0..{MAX_CAN_ID:X} (hex, 29 bits)")
            terms.append((*values, invert))
        return cls(tuple(terms))

    def passes(self, can_id: int) -> bool:
        """Whether a frame of identifier ``can_id`` passes (any term does)."""
        if not self.terms:
            return True
        return any(((can_id & m) == (i & m)) != inv for i, m, inv in self.terms)
