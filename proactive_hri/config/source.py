"""The one reader of the project's YAML and JSON files: YAML 1.2 core scalars, source positions,
and bounds against hostile files.

PyYAML's default resolver speaks YAML 1.1: `on`, `off`, `yes`, `no` become booleans (a state
called `off` would silently be `False`), `010` is octal, `1_000` and `12:30` are numbers, dates
become `datetime`, and `1e9` is a string. This reader resolves plain scalars by the YAML 1.2 core
schema only (null, true/false, decimal/0o/0x integers, decimals with exponents, `.inf`, `.nan`);
everything else is a string. Only the core tags construct (no `!!binary`, `!!set`, `!!python/...`),
merge keys (`<<`) are refused, and duplicate keys are errors at every level.

Every mapping and sequence records where it, each of its keys, each of its values and each of
its items came from (`LocDict.at`, `LocDict.value_at`, `LocList.at`), so errors name
`file:line:col`. Every problem is a `SourceError` whose `str()` is that one line.

Bounds (module constants; a file beyond one is one located error, never a hang or a traceback):
`MAX_BYTES` of text, `MAX_DEPTH` of nesting (aliases included), `MAX_NODES` written, and
`MAX_ALIAS_NODES` that aliases may add when expanded (a "billion laughs" file of nested aliases
is refused at the alias that exceeds the budget, before anything is built).

YAML 1.2 reads `.nan`, `.inf` and `1e999` (which overflows) as floats; schema code rejects them
with `finite_number` (one value) or `fields` (a whole tree, every problem located).
"""

from __future__ import annotations

import math
import os
import re
import stat
from dataclasses import dataclass
from pathlib import Path

import yaml

from .errors import InputError

# The largest shipped file (the intent model JSON) is 10 KB and charts are about 6 KB; 1 MiB leaves
# room for generated files while pure-Python parsing of a file at the limit stays a few seconds.
MAX_BYTES = 1 << 20
# Collections inside collections (scalars do not count). A chart nests two per sub-state
# (`states:` -> the state), so 100 is some 45 sub-states deep.
# The composer and constructor recurse about twice per level, far from Python's 1000 frames.
MAX_DEPTH = 100
# Nodes as written: a 1 MiB file of one-character list items has about 500k nodes.
MAX_NODES = 500_000
# Nodes that aliases may add when expanded: anchors for shared blocks of a config are fine,
# a file that multiplies itself is not. Each node costs its consumers a visit.
MAX_ALIAS_NODES = 10_000


@dataclass(frozen=True)
class Where:
    file: str
    line: int  # 1-based
    col: int  # 1-based

    def __str__(self) -> str:
        return f"{self.file}:{self.line}:{self.col}"


class SourceError(InputError):
    """A problem in a source file, located. `str()` is one line: `file:line:col: message`."""

    def __init__(self, message: str, where: Where | None = None, key: str | None = None, hint: str | None = None,
                 file: str | Path | None = None):
        # `file`: the file a problem of no line is about (it cannot be opened or read): it leads the message
        self.problem = message  # what is wrong, without where
        self.file = str(file) if file is not None else (where.file if where else None)
        self.message = f"{file}: {message}" if file is not None and where is None else message
        self.where = where
        self.key = key
        self.hint = hint
        super().__init__(self.line())

    def line(self) -> str:
        text = f"{self.where}: {self.message}" if self.where else self.message
        return f"{text} ({self.hint})" if self.hint else text


class LocDict(dict):
    """A dict that knows where it, each of its keys and each of its values were written."""

    where: Where
    key_where: dict

    def at(self, key) -> Where:
        """Where `key` was written (the mapping's own position for keys added in code)."""
        return self.key_where.get(key, self.where)

    def value_at(self, key) -> Where:
        """Where the value of `key` was written (falls back to the key, then the mapping)."""
        values = getattr(self, "value_where", None) or {}
        return values.get(key) or self.at(key)


class LocList(list):
    where: Where
    item_where: list

    def at(self, index: int) -> Where:
        return self.item_where[index] if 0 <= index < len(self.item_where) else self.where


# ---------------------------------------------------------------- YAML 1.2 core scalars

_INT = re.compile(r"^(?:[-+]?[0-9]+|0o[0-7]+|0x[0-9a-fA-F]+)$")
_FLOAT = re.compile(r"^(?:[-+]?(?:\.[0-9]+|[0-9]+(?:\.[0-9]*)?)(?:[eE][-+]?[0-9]+)?"
                    r"|[-+]?\.(?:inf|Inf|INF)|\.(?:nan|NaN|NAN))$")
_BOOL = re.compile(r"^(?:true|True|TRUE|false|False|FALSE)$")
_NULL = re.compile(r"^(?:~|null|Null|NULL|)$")
MAX_INT_DIGITS = 4000  # Python refuses to convert longer decimal strings (sys.get_int_max_str_digits)

_TAG = "tag:yaml.org,2002:"


class _Bounded(yaml.composer.Composer, yaml.constructor.SafeConstructor, yaml.resolver.Resolver):
    """PyYAML's composer, constructor and resolver, with the bounds and positions of this module."""

    def __init__(self, text: str, name: str):
        yaml.composer.Composer.__init__(self)
        yaml.constructor.SafeConstructor.__init__(self)
        yaml.resolver.Resolver.__init__(self)
        self.source_name = name
        self._depth = 0
        self._nodes = 0
        self._alias_nodes = 0
        self._sizes: dict[int, tuple[int, int]] = {}  # id(node) -> (nodes when expanded, collections deep)

    def where(self, mark) -> Where:
        return Where(self.source_name, mark.line + 1, mark.column + 1)

    def compose_node(self, parent, index):
        """PyYAML's composer, bounded: depth, nodes written, and nodes added by aliases."""
        if self.check_event(yaml.AliasEvent):
            event = self.peek_event()
            node = self.anchors.get(event.anchor)
            if node is not None:  # (an undefined alias is PyYAML's located error)
                if id(node) not in self._sizes:
                    raise SourceError(f"YAML: alias *{event.anchor} is inside the node it names (a recursive alias)",
                                      self.where(event.start_mark))
                size, height = self._sizes[id(node)]
                self._alias_nodes += size
                if self._alias_nodes > MAX_ALIAS_NODES:
                    raise SourceError(f"YAML: aliases expand to more than {MAX_ALIAS_NODES} nodes",
                                      self.where(event.start_mark), hint="write the repeated values out, or fewer aliases")
                if self._depth + height > MAX_DEPTH:
                    raise SourceError(f"YAML: alias *{event.anchor} nests deeper than {MAX_DEPTH} levels",
                                      self.where(event.start_mark))
            return super().compose_node(parent, index)
        self._nodes += 1
        if self._nodes > MAX_NODES:
            raise SourceError(f"YAML: more than {MAX_NODES} values", self.where(self.peek_event().start_mark))
        if self.check_event(yaml.ScalarEvent):
            node = super().compose_node(parent, index)
            self._sizes[id(node)] = (1, 0)
            return node
        self._depth += 1
        if self._depth > MAX_DEPTH:
            raise SourceError(f"YAML: nested deeper than {MAX_DEPTH} levels", self.where(self.peek_event().start_mark))
        try:
            node = super().compose_node(parent, index)
        finally:
            self._depth -= 1
        kids = node.value if isinstance(node, yaml.SequenceNode) else [n for pair in node.value for n in pair]
        sizes = self._sizes
        size = height = 0
        for kid in kids:
            s, h = sizes[id(kid)]
            size += s
            height = h if h > height else height
        sizes[id(node)] = (1 + size, 1 + height)
        return node


class _PyLoader(yaml.reader.Reader, yaml.scanner.Scanner, yaml.parser.Parser, _Bounded):
    def __init__(self, text: str, name: str):
        yaml.reader.Reader.__init__(self, text)  # rejects non-printable characters already
        yaml.scanner.Scanner.__init__(self)
        yaml.parser.Parser.__init__(self)
        _Bounded.__init__(self, text, name)


try:  # libyaml's scanner and parser (events only: composing stays here, bounded) read ~8x faster
    from yaml._yaml import CParser
except ImportError:  # pragma: no cover - PyYAML built without libyaml
    _Loader = _PyLoader
else:
    class _Loader(_Bounded, CParser):
        def __init__(self, text: str, name: str):
            CParser.__init__(self, text)
            _Bounded.__init__(self, text, name)


_Bounded.yaml_implicit_resolvers = {}
for _tag, _rx, _first in (("null", _NULL, ["~", "n", "N", ""]), ("bool", _BOOL, list("tTfF")),
                          ("int", _INT, list("-+0123456789")), ("float", _FLOAT, list("-+0123456789."))):
    _Bounded.add_implicit_resolver(_TAG + _tag, _rx, _first)


def _node_where(loader: _Bounded, node: yaml.Node) -> Where:
    return loader.where(node.start_mark)


def _scalar_error(loader, node, kind: str) -> SourceError:
    return SourceError(f"YAML: {node.value[:40]!r} is not {kind}", _node_where(loader, node))


def _construct_null(loader, node):
    return None


def _construct_bool(loader, node):
    if not _BOOL.match(node.value):
        raise _scalar_error(loader, node, "a boolean (true or false)")
    return node.value.lower() == "true"


def _construct_int(loader, node):
    text = node.value
    if not _INT.match(text):
        raise _scalar_error(loader, node, "an integer")
    if text.startswith("0o"):
        return int(text[2:], 8)
    if text.startswith("0x"):
        return int(text[2:], 16)
    if len(text) > MAX_INT_DIGITS:
        raise SourceError(f"YAML: integer of {len(text)} digits", _node_where(loader, node))
    return int(text)


def _construct_float(loader, node):
    text = node.value
    if not _FLOAT.match(text):
        raise _scalar_error(loader, node, "a number")
    lower = text.lower()
    if lower.endswith(".inf"):
        return -math.inf if lower.startswith("-") else math.inf
    if lower == ".nan":
        return math.nan
    return float(text)  # 1e999 overflows to inf: see finite_number


_SURROGATE = re.compile("[\ud800-\udfff]")


def _construct_str(loader, node):
    text = loader.construct_scalar(node)
    if _SURROGATE.search(text):  # JSON writes characters beyond U+FFFF as surrogate pairs (\ud83d\ude00)
        try:
            text = text.encode("utf-16", "surrogatepass").decode("utf-16")
        except UnicodeDecodeError:
            raise SourceError("YAML: a \\u escape of an unpaired surrogate", _node_where(loader, node)) from None
    return text


def _construct_mapping(loader: _Bounded, node: yaml.MappingNode) -> LocDict:
    result = LocDict()
    result.where = _node_where(loader, node)
    result.key_where = {}
    result.value_where = {}
    for key_node, value_node in node.value:
        key = loader.construct_object(key_node, deep=True)
        if key == "<<" and isinstance(key_node, yaml.ScalarNode) and not key_node.style:  # plain: None or ""
            raise SourceError("YAML merge keys (`<<`) are not supported", _node_where(loader, key_node),
                              hint="write the keys out")
        try:
            hash(key)
        except TypeError:
            raise SourceError("a mapping key must be a plain value", _node_where(loader, key_node)) from None
        if key in result:
            raise SourceError(f"duplicate key {key!r}", _node_where(loader, key_node), key=str(key),
                              hint=f"first written at line {result.key_where[key].line}")
        result[key] = loader.construct_object(value_node, deep=True)
        result.key_where[key] = _node_where(loader, key_node)
        result.value_where[key] = _node_where(loader, value_node)
    return result


def _construct_sequence(loader: _Bounded, node: yaml.SequenceNode) -> LocList:
    result = LocList(loader.construct_object(child, deep=True) for child in node.value)
    result.where = _node_where(loader, node)
    result.item_where = [_node_where(loader, child) for child in node.value]
    return result


def _construct_other(loader, node):
    raise SourceError(f"YAML tag {node.tag!r} is not allowed", _node_where(loader, node),
                      hint="values are mappings, lists, strings, numbers, true/false and null")


_Bounded.yaml_constructors = {}
for _tag, _fn in (("null", _construct_null), ("bool", _construct_bool), ("int", _construct_int),
                  ("float", _construct_float), ("str", _construct_str), ("seq", _construct_sequence),
                  ("map", _construct_mapping)):
    _Bounded.add_constructor(_TAG + _tag, _fn)
_Bounded.add_constructor(None, _construct_other)


# ---------------------------------------------------------------- reading


def parse_yaml(text: str, name: str = "<string>"):
    """Parse YAML (or JSON) text; every problem is a `SourceError` located in `name`."""
    if len(text) > MAX_BYTES:
        raise SourceError(f"file of {len(text)} characters; the reader accepts at most {MAX_BYTES}", Where(name, 1, 1))
    if _Loader is not _PyLoader:
        try:
            return _parse(_Loader, text, name)
        except yaml.YAMLError:
            pass  # PyYAML's own parser decides: it reads what libyaml refuses (JSON's \ud83d\ude00) and words errors alike
    try:
        return _parse(_PyLoader, text, name)
    except yaml.reader.ReaderError as exc:
        raise SourceError(f"YAML: {exc.reason} (character {exc.character:#06x})", _offset_where(text, name, exc.position)) from None
    except yaml.MarkedYAMLError as exc:
        mark = exc.problem_mark or exc.context_mark
        where = Where(name, mark.line + 1, mark.column + 1) if mark else Where(name, 1, 1)
        raise SourceError(f"YAML syntax: {exc.problem or exc.context}", where, hint=_syntax_hint(exc)) from None
    except yaml.YAMLError as exc:
        raise SourceError(f"YAML: {exc}", Where(name, 1, 1)) from None
    except RecursionError:  # pragma: no cover - MAX_DEPTH keeps the composer far from the limit
        raise SourceError("YAML: nested too deeply", Where(name, 1, 1)) from None


def located(value, where: Where):
    """A plain value (mappings, lists, scalars) as `parse_yaml` gives it, every position `where`: a
    config built in code from the values a file of it would hold, without writing and reading the file."""
    if isinstance(value, dict):
        out = LocDict((key, located(item, where)) for key, item in value.items())
        out.where, out.key_where, out.value_where = where, dict.fromkeys(out, where), dict.fromkeys(out, where)
        return out
    if isinstance(value, list):
        items = LocList(located(item, where) for item in value)
        items.where, items.item_where = where, [where] * len(items)
        return items
    return value


def _syntax_hint(exc: yaml.MarkedYAMLError) -> str | None:
    """What PyYAML's wording means for a person: most of its scanner's and parser's errors are a
    line indented one step too far or too little."""
    said = f"{exc.context or ''} {exc.problem or ''}"
    if "'\\t'" in said:
        return "indent with spaces: YAML does not allow tabs"
    if "mapping values are not allowed" in said:
        return "check the indentation of this line and the one above, or quote a value that holds ': '"
    if any(w in said for w in ("block end", "block mapping", "block collection", "simple key")):
        return "check the indentation of this line and the one above"
    return None


def _parse(loader_class, text: str, name: str):
    loader = loader_class(text, name)
    try:
        return loader.get_single_data()
    finally:
        loader.dispose()


def _offset_where(text: str, name: str, offset: int) -> Where:
    before = text[:offset]
    return Where(name, before.count("\n") + 1, offset - (before.rfind("\n") + 1) + 1)


def read_regular(path: str | Path, limit: int = MAX_BYTES) -> bytes:
    """At most `limit` + 1 bytes of a regular file. A FIFO, a device or a socket is refused: reading
    one blocks forever or never ends. Opened without blocking (a FIFO with no writer would block the
    open itself), then the open file is checked, so a file swapped after a stat cannot slip in."""
    path = Path(path)
    try:
        fd = os.open(path, os.O_RDONLY | os.O_NONBLOCK | os.O_CLOEXEC)
    except FileNotFoundError:
        raise SourceError("no such file", file=path) from None
    except OSError as exc:
        raise SourceError(f"cannot read ({exc.strerror or exc})", file=path) from None
    try:
        if not stat.S_ISREG(os.fstat(fd).st_mode):
            what = "a folder" if stat.S_ISDIR(os.fstat(fd).st_mode) else "not a regular file (a pipe, device or socket)"
            raise SourceError(f"is {what}; only regular files are read", file=path)
        os.set_blocking(fd, True)
        with os.fdopen(fd, "rb", closefd=True) as f:
            fd = -1
            return f.read(limit + 1)
    except OSError as exc:
        raise SourceError(f"cannot read ({exc.strerror or exc})", file=path) from None
    finally:
        if fd >= 0:
            os.close(fd)


def read_source(path: str | Path) -> str:
    """A source file's text (at most `MAX_BYTES`); a missing, unreadable, huge or non-regular file is a `SourceError`."""
    path = Path(path)
    data = read_regular(path)
    if len(data) > MAX_BYTES:
        raise SourceError(f"file larger than {MAX_BYTES} bytes", Where(str(path), 1, 1))
    try:
        return data.decode("utf-8")
    except UnicodeDecodeError as exc:
        raise SourceError(f"cannot read ({exc})", file=path) from None


def load_yaml(path: str | Path):
    """Read and parse a YAML file; a missing or unreadable file is a `SourceError` too."""
    return parse_yaml(read_source(path), str(path))


# ---------------------------------------------------------------- values quoted in messages

SHOWN_CHARACTERS = 80  # what a message quotes of a value: enough to recognise it, never a whole file


def shown(value, limit: int = SHOWN_CHARACTERS) -> str:
    """A value as a message quotes it: its repr, bounded to about `limit` characters. A float keeps
    every digit that tells it apart from its neighbours (repr: 0.5000001 is never shown as 0.5); an
    integer too long to print (Python refuses past 4300 digits) is shown by its number of digits."""
    if isinstance(value, bool) or value is None or isinstance(value, float):
        return repr(value)
    if isinstance(value, int):
        if value.bit_length() > 3 * limit:  # over ~70 digits: nobody reads it, and repr may raise
            return f"an integer of about {int(value.bit_length() * math.log10(2)) + 1} digits"
        return repr(value)
    if isinstance(value, str):
        if len(value) <= limit:
            return repr(value)
        return repr(value[:limit])[:-1] + f"... ({len(value)} characters)"
    if isinstance(value, (dict, list, tuple)):
        opening, closing = ("{", "}") if isinstance(value, dict) else ("[", "]")
        items = value.items() if isinstance(value, dict) else value
        parts, length = [], 0
        for item in items:
            if length > limit:
                parts.append(f"... ({len(value)} items)")
                break
            text = (f"{shown(item[0], limit // 2)}: {shown(item[1], limit // 2)}" if isinstance(value, dict)
                    else shown(item, limit // 2))
            parts.append(text)
            length += len(text) + 2
        return opening + ", ".join(parts) + closing
    return shown(str(value), limit)


# ---------------------------------------------------------------- numbers for schema code


def is_number(value) -> bool:
    """An int or a float, not a bool."""
    return isinstance(value, (int, float)) and not isinstance(value, bool)


def finite_number(value, where: Where | None, what: str = "value", limit: float | None = None):
    """`value` when it is a finite number (int or float, not bool) with |value| <= `limit`;
    else a `SourceError` at `where` naming `what`."""
    if not is_number(value):
        raise SourceError(f"{what} must be a number, got {shown(value)}", where)
    if isinstance(value, float) and not math.isfinite(value):
        raise SourceError(f"{what} must be a finite number, got {value!r}", where,
                          hint="YAML reads .nan, .inf and overflowing literals such as 1e999 as non-finite")
    if limit is not None and abs(value) > limit:
        bound = int(limit) if float(limit).is_integer() else limit
        raise SourceError(f"{what} is {shown(value)}, beyond the limit of {shown(bound)}", where)
    return value
