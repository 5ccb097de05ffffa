"""Expressions of the spec language, compiled once into plain Python closures.

An expression is parsed with `ast.parse(mode="eval")` and every node is checked against a
whitelist: numbers, names, `and`/`or`/`not`, comparisons, `+ - * /`, unary minus, and calls of
declared functions by name. No attribute access, subscripts, lambdas, comprehensions, strings
(a property file may pass a quoted name to a function declared to take `text`; a chart never),
keywords or starred arguments; nothing is ever passed to `eval`/`exec`/`compile`. Names resolve
at compile time against a `Scope` (parameters, inputs, include slots, the literals `none`,
`true`, `false`), types are checked against the declarations, and the result is a closure
factory: `make(env)` returns a zero-argument closure bound to one running machine's inputs,
functions and slots.

A chart's numeric parameter is a constant bound per running machine, not per compile: its symbol
carries `at(params)`, the value read from the machine's own `params` when a closure is made, so
one compiled chart serves every drawn value. Whatever the compiler decides from such a value (a
fold, a timer's sign, a constant guard) it records as a `Decision`, and a binding whose values
decide otherwise is compiled afresh (`Chart.bind`).
"""

from __future__ import annotations

import ast
import math
import operator
import re
from dataclasses import dataclass
from typing import Callable

from .language import GOAL_WORD, did_you_mean
from .model import ActionCall, Expr, SpecError
from ..config.source import SourceError, Where
from .vocabulary import Arg, FunctionDecl

MAX_LENGTH = 500
MAX_TEXT = 200  # a quoted argument (a state's dotted path) of a function declared to take `text`
LITERALS = {"none": (None, "goal"), "true": (True, "bool"), "false": (False, "bool")}
# The largest magnitude a number of a chart may have (parameters, timers, literals): far beyond any
# quantity of a behaviour (N, s, Hz, m, odds), and small enough that a few products stay finite.
MAX_NUMBER = 1e9
# Goal literals g1 .. g999 (g1 is goal index 0, as in trial configs); a layout has a handful of goals.
GOAL_LITERAL = re.compile(r"g([1-9][0-9]{0,2})")
_NON_ASCII = re.compile(r"[^\x00-\x7f]")


class ExpressionError(SourceError):
    """An expression that failed while a machine ran (a division by zero): located at the chart's
    `file:line:col`, with the expression's text in `text`; `str()` is one line."""

    def __init__(self, message: str, where: Where | None, text: str):
        super().__init__(f"{message} in `{text}`", where)
        self.text = text


def goal_index(value):
    """The goal a parameter value names: `g2` -> 1, `none` -> None, an index (int >= 0) as is;
    anything else -> ValueError."""
    if isinstance(value, str):
        if value == "none":
            return None
        match = GOAL_LITERAL.fullmatch(value)
        if match:
            return int(match.group(1)) - 1
    elif isinstance(value, int) and not isinstance(value, bool) and value >= 0:
        return value
    raise ValueError(f"{value!r} is not a goal")


def is_goal_literal(value) -> bool:
    return isinstance(value, str) and (value == "none" or GOAL_LITERAL.fullmatch(value) is not None)

_BINOPS = {ast.Add: operator.add, ast.Sub: operator.sub, ast.Mult: operator.mul, ast.Div: operator.truediv}
_CMPOPS = {
    ast.Eq: operator.eq,
    ast.NotEq: operator.ne,
    ast.Lt: operator.lt,
    ast.LtE: operator.le,
    ast.Gt: operator.gt,
    ast.GtE: operator.ge,
}
_SYMBOL = {ast.Add: "+", ast.Sub: "-", ast.Mult: "*", ast.Div: "/", ast.Eq: "==", ast.NotEq: "!=",
           ast.Lt: "<", ast.LtE: "<=", ast.Gt: ">", ast.GtE: ">="}

ALLOWED = "numbers, names, and/or/not, comparisons, + - * /, unary -, and calls of declared functions"


def _clip(x, lo, hi):
    return lo if x < lo else hi if x > hi else x


# Pure arithmetic every chart may call; the application's vocabulary cannot redefine them.
BUILTINS = {
    "min": (FunctionDecl("min", (Arg("a"), Arg("b")), "number", "The smaller of two numbers."), min),
    "max": (FunctionDecl("max", (Arg("a"), Arg("b")), "number", "The larger of two numbers."), max),
    "abs": (FunctionDecl("abs", (Arg("x"),), "number", "Absolute value."), abs),
    "clip": (FunctionDecl("clip", (Arg("x"), Arg("lo"), Arg("hi")), "number", "x limited to [lo, hi]."), _clip),
}


# ---------------------------------------------------------------- parsing and the whitelist


def _fragment(node: ast.AST, text: str) -> str:
    return ast.get_source_segment(text, node) or type(node).__name__


def _reject(what: str, node: ast.AST, expr_text: str, where: Where, hint: str | None = None) -> SpecError:
    return SpecError(f"{what} in expression `{expr_text}`: `{_fragment(node, expr_text)}`", where,
                     hint=hint or f"expressions allow only {ALLOWED}")


def _check_tree(node: ast.AST, text: str, where: Where, texts: bool = False) -> None:
    """Walk the tree; raise on the first node outside the whitelist."""
    if isinstance(node, ast.BoolOp):
        if not isinstance(node.op, (ast.And, ast.Or)):  # pragma: no cover - Python has no other
            raise _reject("operator not allowed", node, text, where)
        children = node.values
    elif isinstance(node, ast.UnaryOp):
        if not isinstance(node.op, (ast.Not, ast.USub, ast.UAdd)):
            raise _reject("operator not allowed", node, text, where)
        children = [node.operand]
    elif isinstance(node, ast.BinOp):
        if type(node.op) not in _BINOPS:
            raise _reject("operator not allowed", node, text, where, hint="arithmetic is + - * / only")
        children = [node.left, node.right]
    elif isinstance(node, ast.Compare):
        for op in node.ops:
            if type(op) not in _CMPOPS:
                raise _reject("comparison not allowed", node, text, where,
                              hint="comparisons are == != < <= > >= only")
        children = [node.left, *node.comparators]
    elif isinstance(node, ast.Name):
        if node.id.startswith("_"):
            raise _reject("names starting with '_' are not allowed", node, text, where)
        children = []
    elif isinstance(node, ast.Constant):
        value = node.value
        if isinstance(value, bool) or value is None:
            word = {True: "true", False: "false", None: "none"}[value]
            raise _reject(f"write `{word}`, not `{value}`,", node, text, where, hint="the literals are true, false and none")
        if not isinstance(value, (int, float)):
            raise _reject("only numbers are literals", node, text, where,
                          hint="strings, bytes and other literals are not part of the language")
        if isinstance(value, complex) or not math.isfinite(value) or abs(value) > MAX_NUMBER:
            raise _reject(f"a number beyond ±{MAX_NUMBER:g}", node, text, where,
                          hint="numbers are finite; 1e999 is infinite")
        children = []
    elif isinstance(node, ast.Call):
        if not isinstance(node.func, ast.Name):
            raise _reject("only a declared function may be called, by its name", node, text, where)
        if node.keywords:
            raise _reject("keyword arguments are not allowed", node, text, where, hint="pass arguments by position")
        if any(isinstance(a, ast.Starred) for a in node.args):
            raise _reject("starred arguments are not allowed", node, text, where)
        # A quoted name (`in_state('negotiate')`) is a literal only as a call's own argument, typed `text`.
        children = [node.func, *(a for a in node.args if not (texts and _is_text(a)))]
    else:
        kinds = {ast.Attribute: "attribute access", ast.Subscript: "subscripts", ast.Lambda: "lambdas",
                 ast.ListComp: "comprehensions", ast.SetComp: "comprehensions", ast.DictComp: "comprehensions",
                 ast.GeneratorExp: "comprehensions", ast.IfExp: "conditional expressions",
                 ast.NamedExpr: "assignments", ast.JoinedStr: "strings", ast.List: "lists",
                 ast.Tuple: "tuples", ast.Dict: "dicts", ast.Set: "sets", ast.Await: "await",
                 ast.Yield: "yield", ast.YieldFrom: "yield", ast.Starred: "starred arguments"}
        what = kinds.get(type(node), type(node).__name__)
        raise _reject(f"{what} not allowed", node, text, where)
    for child in children:
        _check_tree(child, text, where, texts)


def _is_text(node: ast.AST) -> bool:
    return isinstance(node, ast.Constant) and isinstance(node.value, str) and len(node.value) <= MAX_TEXT


def parse_expr(text, where: Where, texts: bool = False) -> Expr:
    """Parse and whitelist one expression. Numbers and booleans written as YAML values are allowed.
    `texts`: quoted names are allowed as call arguments (property files; charts never have them)."""
    if isinstance(text, bool):
        text = "true" if text else "false"
    elif isinstance(text, (int, float)):
        if not math.isfinite(text) or abs(text) > MAX_NUMBER:
            raise SpecError(f"{text!r} is not a number a chart may use: numbers are finite, within ±{MAX_NUMBER:g}",
                            where)
        text = repr(text)
    if not isinstance(text, str):
        raise SpecError(f"expected an expression, got {type(text).__name__} {text!r}", where,
                        hint="write the expression as a string, e.g. `stretch > F_abort`")
    source = text.strip()
    if not source:
        raise SpecError("empty expression", where)
    if len(source) > MAX_LENGTH:
        raise SpecError(f"expression longer than {MAX_LENGTH} characters", where, hint="split it into parameters")
    if "\n" in source or "\r" in source:
        source = " ".join(source.split())
    bad = _NON_ASCII.search(source)
    if bad:  # Python would NFKC-normalise it: a full-width `ｓｔｒｅｔｃｈ` would silently read `stretch`
        raise SpecError(f"non-ASCII character {bad.group()!r} (U+{ord(bad.group()):04X}) at column {bad.start() + 1} "
                        f"of expression `{source}`", where, hint="names and operators are plain ASCII")
    try:
        tree = ast.parse(source, mode="eval").body
    except SyntaxError as exc:
        raise SpecError(f"expression `{source}` does not parse: {exc.msg}", where,
                        hint=f"expressions allow only {ALLOWED}") from None
    except (ValueError, MemoryError, RecursionError) as exc:
        raise SpecError(f"expression `{source[:60]}` cannot be parsed ({type(exc).__name__})", where) from None
    try:
        _check_tree(tree, source, where, texts)
    except RecursionError:
        raise SpecError(f"expression `{source[:60]}…` is nested too deeply", where) from None
    return Expr(source, where, tree)


def parse_action(text, where: Where) -> ActionCall:
    """`name` or `name(arg, ...)`: an action call in an enter/during/exit list."""
    expr = parse_expr(text, where)
    node = expr.tree
    if isinstance(node, ast.Name):
        return ActionCall(node.id, (), expr.text, where)
    if isinstance(node, ast.Call):
        args = tuple(Expr(_fragment(a, expr.text), where, a) for a in node.args)
        return ActionCall(node.func.id, args, expr.text, where)
    raise SpecError(f"`{expr.text}` is not an action call", where,
                    hint="write `action` or `action(arg, ...)` with an action of the vocabulary")


# ---------------------------------------------------------------- types


def type_of_value(value) -> str:
    """The language type of a plain parameter value."""
    if isinstance(value, bool):
        return "bool"
    if isinstance(value, (int, float)):
        return "number"
    if value is None:
        return "any"
    if is_goal_literal(value):
        return "goal"
    if isinstance(value, dict):
        numbers = [v for v in value.values() if isinstance(v, (int, float)) and not isinstance(v, bool)]
        if value and len(numbers) == len(value) and all(0 <= v <= 1 for v in numbers) and abs(sum(numbers) - 1) < 1e-6:
            return "odds"
        return "table"
    if isinstance(value, list):
        return "list"
    return "any"


def accepts(expected: str, actual: str) -> bool:
    """May a value of type `actual` go where `expected` is declared?"""
    if expected == actual:
        return True
    if "text" in (expected, actual):  # a quoted name goes only where `text` is declared
        return False
    if expected == "any" or actual == "any":
        return True
    if expected == "table":
        return actual == "odds"
    return False


def _describe(type_: str) -> str:
    return {"odds": "odds (a table of probabilities summing to 1)", "table": "a table of numbers"}.get(type_, type_)


# ---------------------------------------------------------------- scopes and compiled closures


@dataclass(frozen=True)
class Symbol:
    """What a name means: a constant (a parameter or literal), an input, or an include slot."""

    kind: str  # "const" | "input" | "slot"
    type: str
    value: object = None  # the constant (of a bound parameter: the value it was compiled with)
    key: object = None  # input name or slot index
    origin: str = ""  # for messages: "parameter", "input", "literal", "included parameter"
    at: Callable | None = None  # a bound parameter: params -> its value in one binding


@dataclass(frozen=True)
class Decision:
    """Something the compiler concluded from bound parameters' values: `ask(params)` must answer
    `answer` for a binding to keep the compiled chart (else the chart is compiled for it)."""

    ask: Callable
    answer: object


def _bound(*parts) -> bool:
    """Some of `parts` (Compiled) is a constant of bound parameters."""
    return any(p.at is not None for p in parts)


def _folds(at: Callable, params) -> bool:
    """A bound constant evaluates, finite, for these values (as `fold` requires of a constant)."""
    try:
        value = at(params)
    except (ZeroDivisionError, TypeError, OverflowError):
        return False
    return not (isinstance(value, float) and not math.isfinite(value))


@dataclass
class Scope:
    symbols: dict  # name -> Symbol
    functions: dict  # name -> FunctionDecl
    actions: dict  # name -> ActionDecl (for better messages)
    label: str = ""  # the chart this scope belongs to (for messages)
    goals: dict | None = None  # goal index -> Where of its first literal; shared by a chart's scopes
    decisions: list | None = None  # Decisions taken on bound parameters' values; shared by a chart's scopes

    def decide(self, ask: Callable, answer) -> None:
        if self.decisions is not None:
            self.decisions.append(Decision(ask, answer))

    def lookup(self, name: str, expr: Expr) -> Symbol:
        if name in LITERALS:
            value, type_ = LITERALS[name]
            return Symbol("const", type_, value, origin="literal")
        if GOAL_WORD.fullmatch(name):
            match = GOAL_LITERAL.fullmatch(name)
            if not match:
                raise SpecError(f"{name!r} in `{expr.text}` is not a goal literal", expr.where,
                                hint="goals are g1, g2, ... (g1 is the first goal of the layout)")
            index = int(match.group(1)) - 1
            if self.goals is not None:
                self.goals.setdefault(index, expr.where)
            return Symbol("const", "goal", index, origin="goal literal")
        if name in ("inf", "nan", "infinity"):
            raise SpecError(f"`{name}` in `{expr.text}`: numbers are finite", expr.where)
        sym = self.symbols.get(name)
        if sym is None:
            if name in self.functions:
                raise SpecError(f"function {name!r} must be called: `{name}(...)`", expr.where)
            if name in self.actions:
                raise SpecError(f"{name!r} is an action, not a value: actions go in enter/during/exit", expr.where)
            hint = did_you_mean(name, [*self.symbols, *LITERALS])
            raise SpecError(f"unknown name {name!r} in `{expr.text}` (not a parameter of {self.label or 'this chart'} "
                            "nor a declared input)", expr.where, hint=hint or "declare it under `parameters:`")
        return sym


@dataclass
class Compiled:
    type: str
    const: bool
    value: object  # the constant value when const (of a bound one: with the values compiled)
    make: Callable  # env -> () -> value
    # A bare input or include slot: ("inputs", name) or ("slots", index), so that an operator on it
    # reads `env.inputs[name]` in its own closure instead of calling one more (a guard runs every tick).
    read: tuple | None = None
    at: Callable | None = None  # a constant of bound parameters: params -> its value in one binding
    # The same expression as data, for evaluating it over many machines at once (statecharts/arrays.py):
    # ("const", v), ("bound", at, type), ("input", name), ("slot", i), ("not"|"neg"|"pos", x),
    # ("op", operator, a, b), ("div", a, b) (a divisor known only while running), ("all"|"any", [x, ...]),
    # ("builtin", name, [x, ...]), ("call", name, [x, ...]) (a vocabulary function)
    ir: tuple | None = None

    def value_in(self, env):
        """The constant's value for one machine (its binding's, for a bound one)."""
        return self.value if self.at is None else self.at(env.params)


def _where_read(c: Compiled, env) -> tuple:
    """(container, key) of a bare read, bound to one machine."""
    container, key = c.read
    return getattr(env, container), key


def _const(value, type_, at: Callable | None = None) -> Compiled:
    if at is None:
        return Compiled(type_, True, value, lambda env: (lambda: value), ir=("const", value))

    def make(env):
        bound = at(env.params)
        return lambda: bound

    return Compiled(type_, True, value, make, at=at, ir=("bound", at, type_))


def _at_of(c: Compiled) -> Callable:
    return c.at if c.at is not None else (lambda params, v=c.value: v)


class _Compiler:
    def __init__(self, expr: Expr, scope: Scope):
        self.expr = expr
        self.scope = scope

    def error(self, message: str, node=None, hint: str | None = None) -> SpecError:
        where_text = f" in `{self.expr.text}`" if node is None or _fragment(node, self.expr.text) == self.expr.text else \
            f": `{_fragment(node, self.expr.text)}` in `{self.expr.text}`"
        return SpecError(message + where_text, self.expr.where, hint=hint)

    def fold(self, compiled: list[Compiled], fn, type_: str, node) -> Compiled | None:
        if all(c.const for c in compiled):
            try:
                value = fn(*[c.value for c in compiled])
            except ZeroDivisionError:
                raise self.error("division by zero", node) from None
            except (TypeError, OverflowError) as exc:
                raise self.error(f"cannot evaluate ({exc})", node) from None
            if isinstance(value, float) and not math.isfinite(value):
                raise self.error("the constant overflows", node)
            if not _bound(*compiled):
                return _const(value, type_)
            parts = [_at_of(c) for c in compiled]

            def at(params):
                return fn(*[p(params) for p in parts])

            self.scope.decide(lambda params: _folds(at, params), True)  # no error for these values either
            return _const(value, type_, at)
        return None

    def truth(self, c: Compiled) -> bool:
        """A constant's truth, which the compiler decides on (recorded when it is bound)."""
        if c.at is not None:
            at = c.at
            self.scope.decide(lambda params: bool(at(params)), bool(c.value))
        return bool(c.value)

    def number(self, node) -> Compiled:
        c = self.visit(node)
        if not accepts("number", c.type):
            raise self.error(f"expected a number, got {_describe(c.type)}", node)
        return c

    def boolean(self, node) -> Compiled:
        c = self.visit(node)
        if not accepts("bool", c.type):
            raise self.error(f"expected a boolean, got {_describe(c.type)}", node,
                             hint="compare it, e.g. `stretch > F_abort`")
        return c

    def visit(self, node) -> Compiled:
        method = getattr(self, "visit_" + type(node).__name__)
        return method(node)

    def visit_Constant(self, node):
        return _const(node.value, "text" if isinstance(node.value, str) else "number")

    def visit_Name(self, node):
        sym = self.scope.lookup(node.id, self.expr)
        if sym.kind == "const":
            if isinstance(sym.value, (dict, list)):
                value = sym.value
                return Compiled(sym.type, True, value, lambda env: (lambda: value), ir=("const", value))
            return _const(sym.value, sym.type, sym.at)
        if sym.kind == "input":
            key = sym.key

            def make_input(env):
                inputs = env.inputs
                return lambda: inputs[key]

            return Compiled(sym.type, False, None, make_input, ("inputs", key), ir=("input", key))
        index = sym.key

        def make_slot(env):
            slots = env.slots
            return lambda: slots[index]

        return Compiled(sym.type, False, None, make_slot, ("slots", index), ir=("slot", index))

    def visit_UnaryOp(self, node):
        if isinstance(node.op, ast.Not):
            a = self.boolean(node.operand)
            folded = self.fold([a], operator.not_, "bool", node)
            if folded:
                return folded
            return Compiled("bool", False, None, _negate(a), ir=("not", a.ir))
        a = self.number(node.operand)
        fn = operator.neg if isinstance(node.op, ast.USub) else operator.pos
        folded = self.fold([a], fn, "number", node)
        if folded:
            return folded
        ma = a.make
        return Compiled("number", False, None, lambda env: (lambda f: lambda: fn(f()))(ma(env)),
                        ir=("neg" if fn is operator.neg else "pos", a.ir))

    def visit_BinOp(self, node):
        a, b = self.number(node.left), self.number(node.right)
        fn = _BINOPS[type(node.op)]
        folded = self.fold([a, b], fn, "number", node)
        if folded:
            return folded
        if isinstance(node.op, ast.Div):
            if b.const:
                if b.value == 0:
                    raise self.error("division by zero", node)
                if b.at is not None:
                    at = b.at
                    self.scope.decide(lambda params: at(params) == 0, False)
            else:
                return Compiled("number", False, None, _divide(a, b, self.expr.where, _fragment(node, self.expr.text)),
                                ir=("div", a.ir, b.ir))
        return Compiled("number", False, None, _binary(fn, a, b), ir=("op", fn, a.ir, b.ir))

    def visit_BoolOp(self, node):
        parts = [self.boolean(v) for v in node.values]
        is_and = isinstance(node.op, ast.And)
        # constants decide or vanish
        live = []
        for p in parts:
            if p.const:
                if self.truth(p) != is_and:  # false in `and`, true in `or`
                    return _const(not is_and, "bool")
                continue
            live.append(p)
        if not live:
            return _const(is_and, "bool")
        if len(live) == 1:
            return live[0]
        return Compiled("bool", False, None, _all(live) if is_and else _any(live),
                        ir=("all" if is_and else "any", [p.ir for p in live]))

    def visit_Compare(self, node):
        operands = [node.left, *node.comparators]
        compiled = [self.visit(o) for o in operands]
        pairs = []
        for op, (left, right), (ln, rn) in zip(node.ops, zip(compiled, compiled[1:]), zip(operands, operands[1:])):
            fn = _CMPOPS[type(op)]
            if isinstance(op, (ast.Eq, ast.NotEq)):
                ok = accepts(left.type, right.type) or accepts(right.type, left.type)
                if not ok or "odds" in (left.type, right.type) or "table" in (left.type, right.type):
                    hint = "a goal is g1, g2, ..., none, or a goal input or parameter" if "goal" in (left.type, right.type) else None
                    raise self.error(f"cannot compare {_describe(left.type)} with {_describe(right.type)}", node, hint=hint)
            else:
                for c, n in ((left, ln), (right, rn)):
                    if not accepts("number", c.type):
                        raise self.error(f"`{_SYMBOL[type(op)]}` needs numbers, got {_describe(c.type)}", n)
            folded = self.fold([left, right], fn, "bool", node)
            pairs.append(folded or Compiled("bool", False, None, _binary(fn, left, right), ir=("op", fn, left.ir, right.ir)))
        result = pairs[0]
        for nxt in pairs[1:]:
            if result.const and nxt.const:
                ra, na = _at_of(result), _at_of(nxt)
                at = (lambda params, ra=ra, na=na: ra(params) and na(params)) if _bound(result, nxt) else None
                result = _const(result.value and nxt.value, "bool", at)
            else:
                result = Compiled("bool", False, None, _all([result, nxt]), ir=("all", [result.ir, nxt.ir]))
        return result

    def visit_Call(self, node):
        name = node.func.id
        if name in BUILTINS:
            decl, fn = BUILTINS[name]
            args = self.arguments(decl, node.args, node, "function")
            folded = self.fold(args, fn, "number", node)
            if folded:
                return folded
            return Compiled("number", False, None, _call(lambda env: fn, args), ir=("builtin", name, [a.ir for a in args]))
        decl = self.scope.functions.get(name)
        if decl is None:
            if name in self.scope.actions:
                raise self.error(f"{name!r} is an action; a guard may call only functions", node,
                                 hint="actions go in enter/during/exit")
            if name in self.scope.symbols:
                raise self.error(f"{name!r} is not a function", node)
            hint = did_you_mean(name, [*self.scope.functions, *BUILTINS])
            raise self.error(f"unknown function {name!r}", node, hint=hint or
                             f"declared functions: {', '.join(sorted(self.scope.functions)) or 'none'}")
        args = self.arguments(decl, node.args, node, "function")
        return Compiled(decl.returns, False, None, _call(lambda env: env.functions[name], args),
                        ir=("call", name, [a.ir for a in args]))

    def arguments(self, decl, arg_nodes, node, kind: str) -> list[Compiled]:
        if len(arg_nodes) != len(decl.args):
            want = ", ".join(f"{a.name}: {a.type}" for a in decl.args) or "no arguments"
            raise self.error(f"{kind} {decl.name!r} takes {len(decl.args)} argument(s), got {len(arg_nodes)}",
                             node, hint=f"{decl.name}({want})")
        compiled = []
        for arg_node, arg in zip(arg_nodes, decl.args):
            c = self.visit(arg_node)
            if not accepts(arg.type, c.type):
                hint = "a goal is g1, g2, ..., none, or a goal input or parameter" if arg.type == "goal" else None
                raise self.error(f"argument {arg.name!r} of {decl.name!r} must be {_describe(arg.type)}, "
                                 f"got {_describe(c.type)}", arg_node, hint=hint)
            if arg.type == "odds" and c.const and type_of_value(c.value) != "odds":
                raise self.error(f"argument {arg.name!r} of {decl.name!r} must be odds: probabilities in [0, 1] "
                                 f"summing to 1, got {c.value!r}", arg_node)
            compiled.append(c)
        return compiled


def _binary(fn, a: Compiled, b: Compiled):
    """`fn(a, b)`; a constant operand is bound, a bare read is read in the same closure."""
    ma, mb = a.make, b.make
    if b.const:
        if a.read:
            def make(env):
                da, ka = _where_read(a, env)
                vb = b.value_in(env)
                return lambda: fn(da[ka], vb)
        else:
            def make(env):
                fa, vb = ma(env), b.value_in(env)
                return lambda: fn(fa(), vb)
    elif a.const:
        if b.read:
            def make(env):
                db, kb = _where_read(b, env)
                va = a.value_in(env)
                return lambda: fn(va, db[kb])
        else:
            def make(env):
                fb, va = mb(env), a.value_in(env)
                return lambda: fn(va, fb())
    elif a.read and b.read:
        def make(env):
            (da, ka), (db, kb) = _where_read(a, env), _where_read(b, env)
            return lambda: fn(da[ka], db[kb])
    else:
        def make(env):
            fa, fb = ma(env), mb(env)
            return lambda: fn(fa(), fb())
    return make


def _negate(a: Compiled):
    if a.read:
        def make(env):
            da, ka = _where_read(a, env)
            return lambda: not da[ka]
    else:
        ma = a.make

        def make(env):
            fa = ma(env)
            return lambda: not fa()
    return make


def _call(function, args: list[Compiled]):
    """`fn(*args)` with `fn = function(env)`: constant arguments are bound, the first argument may
    be computed (`clip(x, 0, hi)`, `at_goal(g)`, `min(x, k)`); other shapes call each argument."""
    makers = [a.make for a in args]
    if not args:
        return function
    rest_const = all(a.const for a in args[1:])
    if rest_const and len(args) <= 3:
        rest = args[1:]
        first = args[0]
        if first.const:
            def make(env):
                fn, values = function(env), tuple(a.value_in(env) for a in args)
                return lambda: fn(*values)
            return make
        m0 = first.make
        if not rest:
            def make(env):
                fn, f0 = function(env), m0(env)
                return lambda: fn(f0())
        elif len(rest) == 1:
            def make(env):
                fn, f0, v1 = function(env), m0(env), rest[0].value_in(env)
                return lambda: fn(f0(), v1)
        else:
            def make(env):
                fn, f0, v1, v2 = function(env), m0(env), rest[0].value_in(env), rest[1].value_in(env)
                return lambda: fn(f0(), v1, v2)
        return make
    if len(args) == 2:
        def make(env):
            fn, f0, f1 = function(env), makers[0](env), makers[1](env)
            return lambda: fn(f0(), f1())
        return make

    def make(env):
        fn, fs = function(env), [m(env) for m in makers]
        return lambda: fn(*[f() for f in fs])
    return make


def _divide(a: Compiled, b: Compiled, where: Where, text: str):
    """`a / b` with a divisor known only while running: a zero divisor is a located `ExpressionError`."""
    ma, mb = a.make, b.make

    def make(env):
        fa, fb = ma(env), mb(env)

        def divide():
            try:
                return fa() / fb()
            except ZeroDivisionError:
                raise ExpressionError("division by zero", where, text) from None

        return divide

    return make


def _all(parts: list[Compiled]):
    """`a and b and ...` in one closure: the parts in order, the first falsy one's value."""
    makers = [p.make for p in parts]
    if len(makers) == 2:
        def make(env):
            f0, f1 = makers[0](env), makers[1](env)
            return lambda: f0() and f1()
    elif len(makers) == 3:
        def make(env):
            f0, f1, f2 = (m(env) for m in makers)
            return lambda: f0() and f1() and f2()
    else:
        def make(env):
            fs = [m(env) for m in makers]

            def every():
                value = True
                for f in fs:
                    value = f()
                    if not value:
                        return value
                return value
            return every
    return make


def _any(parts: list[Compiled]):
    """`a or b or ...` in one closure: the parts in order, the first truthy one's value."""
    makers = [p.make for p in parts]
    if len(makers) == 2:
        def make(env):
            f0, f1 = makers[0](env), makers[1](env)
            return lambda: f0() or f1()
    elif len(makers) == 3:
        def make(env):
            f0, f1, f2 = (m(env) for m in makers)
            return lambda: f0() or f1() or f2()
    else:
        def make(env):
            fs = [m(env) for m in makers]

            def some():
                value = False
                for f in fs:
                    value = f()
                    if value:
                        return value
                return value
            return some
    return make


def compile_expr(expr: Expr, scope: Scope, expected: str | None = None, role: str = "expression") -> Compiled:
    """Resolve names, check types, and build the closure factory of one expression."""
    comp = _Compiler(expr, scope)
    try:
        result = comp.visit(expr.tree)
    except RecursionError:
        raise SpecError(f"{role} `{expr.text[:60]}` is nested too deeply", expr.where) from None
    if expected and not accepts(expected, result.type):
        raise SpecError(f"{role} `{expr.text}` must be {_describe(expected)}, got {_describe(result.type)}",
                        expr.where)
    return result


def compile_action(call: ActionCall, scope: Scope) -> Callable:
    """Check an action call against its declaration; return `make(env) -> () -> None`."""
    decl = scope.actions.get(call.name)
    if decl is None:
        if call.name in scope.functions:
            raise SpecError(f"{call.name!r} is a function (a query for guards), not an action", call.where)
        hint = did_you_mean(call.name, scope.actions)
        raise SpecError(f"unknown action {call.name!r} in `{call.text}`", call.where,
                        hint=hint or f"declared actions: {', '.join(sorted(scope.actions)) or 'none'}")
    comp = _Compiler(Expr(call.text, call.where, None), scope)
    args = comp.arguments(decl, [a.tree for a in call.args], None, "action")
    name = call.name
    makers = [a.make for a in args]
    consts = [a.const for a in args]

    def make(env):
        fn = env.actions[name]
        if not makers:
            return fn
        if len(makers) == 1:
            if consts[0]:
                v0 = args[0].value_in(env)
                return lambda: fn(v0)
            f0 = makers[0](env)
            return lambda: fn(f0())
        fs = [m(env) for m in makers]
        return lambda: fn(*[f() for f in fs])

    make.arguments = tuple(args)  # the compiled arguments (their `ir`: statecharts/arrays.py)
    return make
