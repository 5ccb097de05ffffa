"""The expression compiler: whitelist, names, types, folding, closures."""

import ast
import builtins

import pytest

from proactive_hri.statecharts import SpecError
from proactive_hri.config.source import Where
from proactive_hri.statecharts.expressions import Scope, Symbol, compile_expr, parse_action, parse_expr

W = Where("t.yaml", 3, 5)


class Env:
    def __init__(self, **inputs):
        self.inputs = {"x": 1.0, "flag": True, "seen": 2, **inputs}
        self.functions = {"near": lambda g: g == 2, "gain": lambda k: 2 * k}
        self.slots = [7]


@pytest.fixture
def scope(vocab):
    symbols = {name: Symbol("input", d.type, key=name) for name, d in vocab.inputs.items()}
    symbols.update(k=Symbol("const", "number", 2.0), odds=Symbol("const", "odds", {"a": 1.0}),
                   s=Symbol("slot", "goal", key=0))
    return Scope(symbols, vocab.functions, vocab.actions)


def value(text, scope, env=None, expected=None):
    c = compile_expr(parse_expr(text, W), scope, expected)
    return c.make(env or Env())()


@pytest.mark.parametrize("text, expected", [
    ("x + k * 2", 5.0), ("-x", -1.0), ("x / 4", 0.25), ("x > 0 and flag", True), ("not flag or x < 0", False),
    ("0 < x < 2", True), ("0 < x < 0.5", False), ("seen == g3", True), ("seen != none", True), ("near(seen)", True),
    ("gain(x) == 2", True), ("s == g8", True), ("min(x, k)", 1.0), ("max(x, k)", 2.0), ("abs(-x)", 1.0),
    ("clip(x * 10, 0, k)", 2.0), ("true", True), ("none == seen", False), ("1e3 > x", True),
    # each shape the closures specialise: reads beside constants or reads, n-ary and/or, bound arguments
    ("2 - x", 1.0), ("seen == s", False), ("not flag", False), ("not x > k", True), ("near(g3)", True),
    ("clip(x, 0, k)", 1.0), ("min(k, x)", 1.0), ("x > 0 and flag and seen == g3 and x < 2", True),
    ("x > 0 and flag and x > 2 and seen == g3", False), ("x < 0 or not flag or seen != g3 or x > 0", True),
    ("x < 0 or not flag or x > 2", False),
])
def test_values(scope, text, expected):
    assert value(text, scope) == expected


def test_inputs_are_read_at_call_time(scope):
    env = Env()
    fn = compile_expr(parse_expr("x > k", W), scope).make(env)
    assert fn() is False
    env.inputs["x"] = 3.0
    assert fn() is True


def test_constants_fold(scope):
    c = compile_expr(parse_expr("k * 3 + 1 > 6 and true", W), scope)
    assert c.const and c.value is True
    c = compile_expr(parse_expr("flag or true", W), scope)
    assert c.const and c.value is True


@pytest.mark.parametrize("text, message", [
    ("x + flag", "expected a number, got bool"),
    ("flag and x", "expected a boolean, got number"),
    ("seen < 1", "`<` needs numbers, got goal"),
    ("odds == 1", "cannot compare odds"),
    ("flag == x", "cannot compare bool with number"),
    ("near(flag)", "argument 'g' of 'near' must be goal, got bool"),
    ("near()", "function 'near' takes 1 argument(s), got 0"),
    ("push(1) > 0", "'push' is an action; a guard may call only functions"),
    ("near", "function 'near' must be called"),
    ("k(1)", "'k' is not a function"),
    ("xx > 1", "unknown name 'xx'"),
    ("k / 0 > 1", "division by zero"),
])
def test_type_and_name_errors(scope, text, message):
    with pytest.raises(SpecError) as err:
        compile_expr(parse_expr(text, W), scope, "bool")
    assert message in err.value.message and err.value.where == W


@pytest.mark.parametrize("text", [
    "x.__class__", "__import__('os')", "open('f')", "eval('1')", "(lambda: 1)()", "[1][0]", "x if flag else 1",
    "{1: 2}", "(x := 1)", "f'{x}'", "'a'", "b'a'", "near(*[1])", "near(g=1)", "x ** 2", "x // 2", "x % 2",
    "x in k", "x is none", "~x", "x << 1", "x & 1", "[i for i in k]", "None", "...", "x; y", "import os",
    "lambda: 1", "await x", "(yield)", "x[1:2]",
])
def test_whitelist_rejects(text):
    with pytest.raises(SpecError) as err:
        parse_expr(text, W)
    assert err.value.where == W


def test_nothing_reaches_eval_exec_or_compile(scope, monkeypatch):
    """`ast.parse` compiles to an AST only; nothing compiles code objects, evals or execs user text."""
    real_compile = builtins.compile
    seen = []

    def forbidden(*args, **kwargs):
        seen.append(args)
        raise AssertionError("user text reached eval/exec")

    def ast_only(source, filename, mode, flags=0, *args, **kwargs):
        if not flags & ast.PyCF_ONLY_AST:
            forbidden(source)
        return real_compile(source, filename, mode, flags, *args, **kwargs)

    monkeypatch.setattr(builtins, "eval", forbidden)
    monkeypatch.setattr(builtins, "exec", forbidden)
    monkeypatch.setattr(builtins, "compile", ast_only)
    result = value("clip(x * k, 0, 10) > 1 and near(seen)", scope)
    monkeypatch.undo()
    assert result is True and not seen


@pytest.mark.parametrize("text", ["(" * 240 + "x" + ")" * 240, "-" * 490 + "x", "not " * 120 + "flag",
                                  "[" * 240 + "]" * 240])
def test_deep_nesting_parses_or_is_a_spec_error(scope, text):
    try:
        compile_expr(parse_expr(text, W), scope)
    except SpecError as exc:
        assert exc.where == W


def test_long_expressions_are_rejected():
    with pytest.raises(SpecError, match="longer than"):
        parse_expr("x + " * 200 + "x", W)


@pytest.mark.parametrize("text, name, nargs", [("act", "act", 0), ("act()", "act", 0), ("push(-k * 2)", "push", 1)])
def test_action_calls(text, name, nargs):
    call = parse_action(text, W)
    assert call.name == name and len(call.args) == nargs


def test_not_an_action_call():
    with pytest.raises(SpecError, match="is not an action call"):
        parse_action("x + 1", W)
