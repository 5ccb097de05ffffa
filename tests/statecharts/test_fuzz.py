"""Fuzzing the loader and the compiler: every rejection is a located spec error, nothing else escapes,
and nothing in a spec runs."""

from pathlib import Path

from hypothesis import given, strategies as st

from proactive_hri import statecharts
from proactive_hri.runtime.control.vocabulary import ROBOT_VOCABULARY
from proactive_hri.config.source import SourceError, Where
from proactive_hri.statecharts.expressions import Scope, Symbol, compile_expr, parse_expr

BEHAVIOURS = Path(__file__).resolve().parents[2] / "behaviours"
TEXTS = {name: (BEHAVIOURS / f"{name}.yaml").read_text() for name in ("kcg", "follower", "hard", "soft")}

TOKENS = ["to", "when", "after", "states", "initial", "final", "include", "with", "enter", "during", "exit",
          "transitions", "doc", "uses", "parameters", "statechart", ":", "-", "[", "]", "{", "}", ",", "#", "'", '"',
          "\n", "  ", "    ", "true", "none", "null", "0", "-1", "1e9", "x", "agreement", "abort", "commit",
          "__import__('os')", "open('f')", "a.b", "a[0]", "lambda: 1", "conflict and", "not", ">", "==", "(", ")",
          "stretch > F_abort", "ramp_force(1, 2)", "aim(true)", "sample_force(F_max)", "on", "off", "yes", "&a", "*a",
          "!!python/object:os.system", "kcg", "common", "robot_goal", "itself", "\t"]


def check(text: str, name: str = "fuzz.yaml"):
    """Load (relative to behaviours/ so uses/include resolve) and compile; return the error if rejected."""
    try:
        spec = statecharts.loads(text, str(BEHAVIOURS / name), base_dir=BEHAVIOURS, require_bound=False)
        if not spec.is_library:
            statecharts.compile(spec, ROBOT_VOCABULARY)
    except SourceError as exc:
        assert exc.where is not None and exc.where.line >= 1, exc
        assert str(exc).startswith(f"{exc.where.file}:{exc.where.line}:{exc.where.col}: ")
        return exc
    return None


@given(st.text(max_size=300))
def test_random_text(text):
    check(text)


@given(st.lists(st.sampled_from(TOKENS), max_size=60).map(" ".join))
def test_random_token_soup(text):
    check(text)


@st.composite
def mutated(draw):
    name = draw(st.sampled_from(sorted(TEXTS)))
    lines = TEXTS[name].splitlines()
    for _ in range(draw(st.integers(1, 4))):
        i = draw(st.integers(0, len(lines) - 1))
        op = draw(st.sampled_from(["delete", "duplicate", "token", "chars", "swap", "indent"]))
        if op == "delete" and len(lines) > 1:
            del lines[i]
        elif op == "duplicate":
            lines.insert(i, lines[i])
        elif op == "token":
            words = lines[i].split(" ")
            j = draw(st.integers(0, len(words) - 1))
            words[j] = draw(st.sampled_from(TOKENS))
            lines[i] = " ".join(words)
        elif op == "chars" and lines[i]:
            j = draw(st.integers(0, len(lines[i]) - 1))
            lines[i] = lines[i][:j] + draw(st.text(max_size=3)) + lines[i][j + 1:]
        elif op == "swap":
            k = draw(st.integers(0, len(lines) - 1))
            lines[i], lines[k] = lines[k], lines[i]
        else:
            lines[i] = "  " + lines[i]
    return "\n".join(lines) + "\n"


@given(mutated())
def test_mutated_behaviours(text):
    check(text)


def test_the_behaviours_themselves_pass():
    for name, text in TEXTS.items():
        assert check(text, f"{name}.yaml") is None, name


def test_python_tags_do_not_construct_objects():
    err = check("statechart: t\nparameters: {a: !!python/object/apply:os.system ['echo hi']}\n")
    assert err is not None and "YAML" in err.message


# ---------------------------------------------------------------- expressions

W = Where("fuzz.yaml", 1, 1)
SCOPE = Scope({n: Symbol("input", d.type, key=n) for n, d in ROBOT_VOCABULARY.inputs.items()}
              | {"k": Symbol("const", "number", 2.0)},
              ROBOT_VOCABULARY.functions, ROBOT_VOCABULARY.actions)
EXPR_TOKENS = ["stretch", "conflict", "intent", "k", "none", "true", "at_goal", "min", "clip", "(", ")", ",", "+",
               "-", "*", "/", "**", "and", "or", "not", "<", ">=", "==", "!=", "0", "1.5", "1e308", ".", "[", "]",
               "lambda", ":", "'s'", "__class__", "if", "else", "for", "in", "is", "=", ":=", "@", "~", "%", "{", "}"]


def compile_text(text):
    try:
        compile_expr(parse_expr(text, W), SCOPE)
    except SourceError as exc:
        assert exc.where == W
        return False
    return True


@given(st.text(max_size=80))
def test_random_expression_text(text):
    compile_text(text)


@given(st.lists(st.sampled_from(EXPR_TOKENS), min_size=1, max_size=25).map(" ".join))
def test_random_expression_tokens(text):
    called = []
    functions = {name: (lambda *a, name=name: called.append(name)) for name in ROBOT_VOCABULARY.functions}

    class Env:
        inputs = {n: 0.0 for n in ROBOT_VOCABULARY.inputs}
        slots = []

    Env.functions = functions
    try:
        c = compile_expr(parse_expr(text, W), SCOPE)
    except SourceError as exc:
        assert exc.where == W
        return
    assert not called  # compiling calls nothing
    c.make(Env)  # binding calls nothing either
    assert not called
