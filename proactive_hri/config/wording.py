"""How a count reads in a message: `counted(1, "example")` is "1 example", `counted(2, "example")` "2 examples"."""

from __future__ import annotations

IRREGULAR = {"property": "properties", "entry": "entries"}


def plural(n: int, noun: str) -> str:
    """`noun` as it goes with a count of `n` (given in the singular: "property" -> "properties")."""
    return noun if n == 1 else IRREGULAR.get(noun, noun + "s")


def counted(n: int, noun: str) -> str:
    """`n` and its noun: "1 example", "0 examples", "2 properties"."""
    return f"{n} {plural(n, noun)}"
