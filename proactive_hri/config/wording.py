"""How a count reads in a message: `counted(1, "example")` is "1 example", `counted(2, "example")` "2 examples"."""

from __future__ import annotations

IRREGULAR = {"property": "properties", "entry": "entries"}


def plural(n: int, noun: str) -> str:
    """`noun` as it goes with a count of `n` (given in the singular: "property" -> "properties")."""
    return noun if n == 1 else IRREGULAR.get(noun, noun + "s")


def counted(n: int, noun: str) -> str:
    """`n` and its noun: "1 example", "0 examples", "2 properties"."""
    return f"{n} {plural(n, noun)}"


def among(n: int, m: int, noun: str) -> str:
    """"n of m nouns" with its verb, the noun agreeing with m and the verb with n: "1 of 5 trials is",
    "3 of 5 trials are", "0 of 1 trial are"."""
    return f"{n} of {counted(m, noun)} {'is' if n == 1 else 'are'}"
