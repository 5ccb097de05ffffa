"""The few operations whose float and array forms differ: every law takes them from here.

Each law of the loop, the tray and the simulated human is one function over plain numbers. It
runs on one trial's floats (the scalar loop, the UR's real-time path, `verify`) and on arrays over
the trial axis (the lock-step engine), with the same bits per element, because + - * / and sqrt
are exactly rounded either way and everything else a law needs comes from one of the two
namespaces below, given by its driver as `ops`:

- `FLOATS`: Python's own conditional expressions, `math.sqrt`, libm's cos and sin;
- `ARRAYS`: numpy, elementwise, with the floats' semantics kept where numpy's differ (NaN in
  `min`/`max`, division by zero, libm's trig bits: plant/trig.py decides when numpy may be used).

Callers of the array forms run under `np.errstate(all="ignore")`: NaN and division by zero
propagate as IEEE says, which the float forms avoid by never dividing by a zero they test for.
"""

from __future__ import annotations

import ast
import builtins
import copy
import inspect
import math
import textwrap

import numpy as np

from . import trig


class FLOATS:
    """One trial's numbers."""

    @staticmethod
    def clip(v, low, high):
        """`v` within [low, high] (NaN stays NaN)."""
        return high if v > high else (low if v < low else v)

    @staticmethod
    def where(condition, a, b):
        return a if condition else b

    @staticmethod
    def ratios(a, b, d, zero):
        """(a / d, b / d), or (0.0, 0.0) where `zero` (a divisor near 0 the law tests for)."""
        return (0.0, 0.0) if zero else (a / d, b / d)

    @staticmethod
    def positive(v):
        """Python's `max(0.0, v)`: 0.0 unless v > 0 (NaN included)."""
        return v if v > 0.0 else 0.0

    @staticmethod
    def smaller(a, b):
        """Python's `min(a, b)`: b if b < a, else a (NaN included)."""
        return b if b < a else a

    @staticmethod
    def larger(a, b):
        """Python's `max(a, b)`: b if b > a, else a (NaN included)."""
        return b if b > a else a

    @staticmethod
    def invert(condition):
        return not condition

    sqrt = staticmethod(math.sqrt)
    isfinite = staticmethod(math.isfinite)
    sin = staticmethod(math.sin)

    @staticmethod
    def cos_sin(angle):
        return math.cos(angle), math.sin(angle)


class ARRAYS:
    """Arrays over the trial axis (the same bits per element as FLOATS)."""

    @staticmethod
    def clip(v, low, high):
        return np.minimum(np.maximum(v, low), high)

    @staticmethod
    def where(condition, a, b):
        return np.where(condition, a, b)

    @staticmethod
    def ratios(a, b, d, zero):
        qa, qb = a / d, b / d
        if np.count_nonzero(zero):
            np.copyto(qa, 0.0, where=zero), np.copyto(qb, 0.0, where=zero)
        return qa, qb

    @staticmethod
    def positive(v):
        out = np.array(v, dtype=float)
        np.putmask(out, ~(out > 0.0), 0.0)
        return out

    @staticmethod
    def smaller(a, b):
        return np.where(b < a, b, a)

    @staticmethod
    def larger(a, b):
        return np.where(b > a, b, a)

    invert = staticmethod(np.invert)

    sqrt = staticmethod(np.sqrt)
    isfinite = staticmethod(np.isfinite)
    sin = staticmethod(trig.sin)
    cos_sin = staticmethod(trig.cos_sin)


# The float form of each law, `law.floats`: the law's own source with the FLOATS operations that
# are Python's conditional expressions written in place (a call to each, every period, would cost
# more than the law). Their arguments must be plain names or constants: each is evaluated once
# and may be read twice. The other operations (sqrt, isfinite, sin, cos_sin) stay calls.
_INLINE = {
    "clip": "a2 if a0 > a2 else (a1 if a0 < a1 else a0)",
    "where": "a1 if a0 else a2",
    "ratios": "(0.0, 0.0) if a3 else (a0 / a2, a1 / a2)",
    "positive": "a0 if a0 > 0.0 else 0.0",
    "smaller": "a1 if a1 < a0 else a0",
    "larger": "a1 if a1 > a0 else a0",
    "invert": "not a0",
}


class _Inline(ast.NodeTransformer):
    def __init__(self, name: str):
        self.name = name

    def visit_Call(self, node):
        self.generic_visit(node)
        f = node.func
        if not (isinstance(f, ast.Attribute) and isinstance(f.value, ast.Name) and f.value.id == "ops"
                and f.attr in _INLINE):
            return node
        if not all(isinstance(a, (ast.Name, ast.Constant)) for a in node.args):
            raise TypeError(f"law {self.name}: the arguments of ops.{f.attr} must be names or constants")
        template = ast.parse(_INLINE[f.attr], mode="eval").body
        args = {f"a{i}": a for i, a in enumerate(node.args)}

        class Put(ast.NodeTransformer):
            def visit_Name(self, name):
                return args.get(name.id, name)

        return ast.copy_location(Put().visit(template), node)


def law(fn):
    """Mark `fn(..., ops)` a law of the kernel: it runs on arrays with ops=ARRAYS, and
    `fn.floats(..., FLOATS)` is its float form (see _INLINE), for the scalar drivers."""
    source = textwrap.dedent(inspect.getsource(fn))
    tree = ast.parse(source)
    tree.body[0].decorator_list = []
    tree = ast.fix_missing_locations(_Inline(fn.__qualname__).visit(tree))
    ast.increment_lineno(tree, fn.__code__.co_firstlineno - 1)  # tracebacks name the law's own lines
    namespace: dict = {}
    exec(compile(tree, inspect.getsourcefile(fn), "exec"), fn.__globals__, namespace)
    floats = namespace[fn.__name__]
    floats.__qualname__ = f"{fn.__qualname__}.floats"
    fn.floats, fn.floats_tree = floats, tree.body[0]
    return fn


def written_out(fn, args: dict, suffix: str, results: str) -> list[str]:
    """The float form of law `fn` as lines of statements, for code generated from a model (the
    recogniser's scorer): each parameter replaced by the expression `args` gives it, its own local
    names ending in `suffix`, its returned value assigned to `results`."""
    tree = copy.deepcopy(fn.floats_tree)
    body = tree.body[1:] if isinstance(tree.body[0], ast.Expr) else tree.body  # (without the docstring)
    params = {a.arg for a in tree.args.args}

    class Rename(ast.NodeTransformer):
        def visit_Name(self, node):
            if node.id in params:
                return ast.copy_location(ast.parse(args[node.id], mode="eval").body, node)
            if node.id in fn.__globals__ or hasattr(builtins, node.id):
                return node
            return ast.copy_location(ast.Name(node.id + suffix, node.ctx), node)

    *steps, last = [Rename().visit(statement) for statement in body]
    steps.append(ast.Assign([ast.parse(results, mode="eval").body], last.value))
    return [line for statement in steps for line in ast.unparse(ast.fix_missing_locations(statement)).splitlines()]
