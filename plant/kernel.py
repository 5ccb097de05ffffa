"""The few operations whose float and array forms differ: every law takes them from here.

Each law of the loop, the tray and the simulated human is one function over plain numbers (or an
object's, as a plan's fields). It runs on one trial's floats (the scalar loop, the UR's real-time
path, `verify`) and on arrays over the trial axis (the lock-step engine), with the same bits per
element, because + - * / and sqrt are exactly rounded either way and everything else a law needs
comes from one of the two namespaces below, given by its driver as `ops`:

- `FLOATS`: Python's own conditional expressions, `math.sqrt`, libm's cos and sin;
- `ARRAYS`: numpy, elementwise, with the floats' semantics kept where numpy's differ (NaN in
  `min`/`max`, division by zero, libm's trig bits: plant/trig.py decides when numpy may be used).

A law may branch per trial: `if ops.any(m):` guards work some trials need, `if ops.all(m):` work
they all need. One trial's floats take the branch where its own `m` holds; arrays take it, for
every trial, where any (all) of them need it, and `ops.put(a, m, b)` (b where m, else a) keeps
each result only where it belongs. So one trial skips what it does not need, and many are
computed together.

Callers of the array forms run under `np.errstate(all="ignore")`: NaN and division by zero
propagate as IEEE says, which the float forms avoid by never dividing by a zero they test for.
"""

from __future__ import annotations

import __future__
import ast
import builtins
import linecache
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
    def put(a, condition, b):
        """b where `condition`, else a."""
        return b if condition else a

    @staticmethod
    def any(condition):
        """Whether the work an `if` guards is needed: for one trial, its condition."""
        return condition

    all = any  # (one trial's condition holds for all of it)

    @staticmethod
    def ratios(a, b, d, zero):
        """(a / d, b / d), or (0.0, 0.0) where `zero` (a divisor near 0 the law tests for)."""
        return (0.0, 0.0) if zero else (a / d, b / d)

    @staticmethod
    def ratio(a, d, zero):
        """a / d, or 0.0 where `zero` (a divisor near 0 the law tests for)."""
        return 0.0 if zero else a / d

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

    @staticmethod
    def products(a, b):
        """[a_0 b_0, a_1 b_1, ...]."""
        return [u * v for u, v in zip(a, b)]

    # (builtins, not descriptors: `FLOATS.sqrt(x)` is looked up as fast as a global, a staticmethod slower)
    sqrt = math.sqrt
    isfinite = math.isfinite
    sin = math.sin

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
    def put(a, condition, b):
        """b where `condition`, else a, written into `a` (np.where without its new array): `a` must be
        an array the law made itself, never one it was given."""
        np.putmask(a, condition, b)
        return a

    any = staticmethod(np.count_nonzero)  # (an `if` guards work some trial needs: all are computed, taken where needed)

    @staticmethod
    def all(condition):
        return np.count_nonzero(condition) == condition.size

    @staticmethod
    def ratios(a, b, d, zero):
        qa, qb = a / d, b / d
        if np.count_nonzero(zero):
            np.copyto(qa, 0.0, where=zero), np.copyto(qb, 0.0, where=zero)
        return qa, qb

    @staticmethod
    def ratio(a, d, zero):
        q = a / d
        if np.count_nonzero(zero):
            np.copyto(q, 0.0, where=zero)
        return q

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
    products = staticmethod(np.multiply)  # (one product of arrays the caller has shaped to pair them)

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
    "put": "a2 if a1 else a0",
    "any": "a0",
    "all": "a0",
    "ratios": "(0.0, 0.0) if a3 else (a0 / a2, a1 / a2)",
    "ratio": "0.0 if a2 else a0 / a1",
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
    `fn.floats(..., FLOATS)` is its float form (see _INLINE), for the scalar drivers, with the laws
    it calls (those defined before it) written in place, as a driver has them."""
    tree = _WriteInPlace(fn.__globals__).visit(_Inline(fn.__qualname__).visit(_own_tree(fn)))
    tree = ast.fix_missing_locations(tree)
    namespace: dict = {}
    exec(compile(tree, fn.__code__.co_filename, "exec", _FLAGS, dont_inherit=True), fn.__globals__, namespace)
    floats = namespace[fn.__name__]
    floats.__qualname__ = f"{fn.__qualname__}.floats"
    floats.floats_tree, floats.law_globals = tree.body[0], fn.__globals__  # what a driver writes in place
    fn.floats, fn.floats_tree, fn.law_globals = floats, tree.body[0], fn.__globals__
    return fn


def _last_line(code) -> int:
    """The last line of a function's code (its nested functions' included)."""
    last = max((end for _, end, _, _ in code.co_positions() if end is not None), default=code.co_firstlineno)
    return max([last] + [_last_line(c) for c in code.co_consts if hasattr(c, "co_positions")])


def _own_tree(fn) -> ast.Module:
    """A module of `fn`'s own definition, undecorated, at its lines in its file (tracebacks name
    them). Parsed from its lines alone: `inspect.getsource` tokenises them in Python, ten times slower."""
    code = fn.__code__
    lines = linecache.getlines(code.co_filename)[code.co_firstlineno - 1:_last_line(code)]
    tree = ast.parse("\n" * (code.co_firstlineno - 1) + textwrap.dedent("".join(lines)), code.co_filename)
    tree.body[0].decorator_list = []
    return tree


_PLACE = ("lineno", "col_offset", "end_lineno", "end_col_offset")


def _copy(node, at=None):
    """A copy of a syntax tree, every node of it at the place of node `at` if given (copy.deepcopy
    is three times slower, and laws are copied as their modules are imported)."""
    if isinstance(node, list):
        return [_copy(n, at) for n in node]
    if not isinstance(node, ast.AST):
        return node
    new = node.__class__.__new__(node.__class__)
    new.__dict__.update({k: _copy(v, at) if isinstance(v, (ast.AST, list)) else v for k, v in node.__dict__.items()})
    if at is not None and "lineno" in new.__dict__:
        new.__dict__.update({k: getattr(at, k) for k in _PLACE})
    return new


_FLAGS = __future__.annotations.compiler_flag  # (the laws' and the drivers' modules use it)
_MISSING = object()


def _expand(fn, args: dict, suffix: str, reads_global, finish, at=None) -> list | None:
    """Law `fn`'s float form as statements, its parameters given by the expressions `args`, its own
    names ending in `suffix`, and each value it returns handed to `finish` (which gives the
    statements that take it); None unless it is assignments, `if`s of them and returns, a return
    in an `if` at most (with no else: the rest is its else). `reads_global(name)` says whether a
    global it reads is the caller's too. Its statements are placed at node `at` (the call), if given."""
    tree = _copy(fn.floats_tree, at)
    body = tree.body[1:] if isinstance(tree.body[0], ast.Expr) else tree.body
    params = [a.arg for a in tree.args.args]
    stored = {n.id for s in body for n in ast.walk(s) if isinstance(n, ast.Name) and isinstance(n.ctx, ast.Store)}
    given, bound = {}, []
    for name in params:  # an expression (but a name's attribute) or a parameter the law assigns: bound to a local first, in order
        arg = args[name]
        if name in stored or not _read_in_place(arg):
            bound.append(_located(ast.Assign([_located(ast.Name(name + suffix, ast.Store()), arg)], arg), arg))
        else:
            given[name] = arg

    class Rename(ast.NodeTransformer):
        def visit_Name(self, node):
            if node.id in given:
                return ast.copy_location(_copy(given[node.id]), node)
            if node.id in params or node.id in stored:
                return ast.copy_location(ast.Name(node.id + suffix, node.ctx), node)
            if not reads_global(node.id):
                raise TypeError(f"law {fn.__qualname__} reads {node.id}, which its caller does not have")
            return node

    def lower(statements):
        out = []
        for i, statement in enumerate(statements):
            if isinstance(statement, ast.Return) and statement.value is not None:
                return out + finish(statement.value)
            if _plain([statement]):
                out.append(statement)
                continue
            if isinstance(statement, ast.If) and not statement.orelse:  # an early return: the rest is its else
                then, rest = lower(statement.body), lower(statements[i + 1:])
                return None if then is None or rest is None else out + [_located(ast.If(statement.test, then, rest), statement)]
            return None
        return None  # (no return at the end)

    written = lower([Rename().visit(statement) for statement in body])
    return None if written is None else bound + written


def _read_in_place(arg) -> bool:
    """Whether an argument is read where the law reads its parameter, not bound first: a name, a
    constant, or a name's attribute (`self.limit`: read only where the law's branches need it)."""
    while isinstance(arg, ast.Attribute):
        arg = arg.value
    return isinstance(arg, (ast.Name, ast.Constant))


def _plain(statements: list) -> bool:
    """Assignments, and `if`s of them: statements that return nothing."""
    return all(isinstance(s, (ast.Assign, ast.AugAssign)) or (isinstance(s, ast.If) and _plain(s.body) and _plain(s.orelse))
               for s in statements)


def written_out(fn, args: dict, suffix: str, results: str) -> list[str]:
    """The float form of law `fn` as lines of statements, for code generated from a model (the
    recogniser's scorer): each parameter replaced by the expression `args` gives it, its own local
    names ending in `suffix`, its returned value assigned to `results`."""
    given = {name: ast.parse(text, mode="eval").body for name, text in args.items()}
    target = ast.parse(results, mode="eval").body
    steps = _expand(fn, given, suffix, lambda name: name in fn.__globals__ or hasattr(builtins, name),
                    lambda value: [ast.Assign([_copy(target)], value)])
    return [line for statement in steps for line in ast.unparse(ast.fix_missing_locations(statement)).splitlines()]


class _WriteInPlace(ast.NodeTransformer):
    """In a driver: `TARGETS = L(args)` and `return L(args)`, L a law's float form (a name or a
    dotted name of the driver's globals), become the law's own statements."""

    def __init__(self, namespace: dict):
        self.namespace, self.n = namespace, 0

    def _law(self, node, finish):
        """The statements of the law statement `node` calls, or None if it calls none that can be written in place."""
        value = node.value
        if not (isinstance(value, ast.Call) and not value.keywords
                and not any(isinstance(a, ast.Starred) for a in value.args)):
            return None
        parts, f = [], value.func
        while isinstance(f, ast.Attribute):
            parts.append(f.attr)
            f = f.value
        if not isinstance(f, ast.Name) or f.id not in self.namespace:
            return None
        target = self.namespace[f.id]
        for attr in reversed(parts):
            target = getattr(target, attr, None)
        if getattr(target, "floats_tree", None) is None or len(value.args) != len(target.floats_tree.args.args):
            return None
        self.n += 1
        names = [a.arg for a in target.floats_tree.args.args]
        mine = target.law_globals

        def reads_global(name):
            ours = self.namespace.get(name, builtins.__dict__.get(name, _MISSING))
            return mine.get(name, builtins.__dict__.get(name)) is ours

        return _expand(target, dict(zip(names, value.args)), f"__{self.n}", reads_global, finish, node)

    def visit_Assign(self, node):
        written = self._law(node, lambda value: [_located(a, node) for a in _assigned(node.targets, value)])
        return node if written is None else written

    def visit_Return(self, node):
        written = self._law(node, lambda value: [_located(ast.Return(value), node)])
        return node if written is None else written


def _located(node, at):
    return ast.copy_location(node, at)


def _assigned(targets: list, value) -> list:
    """`targets = value`; `a, b, c.d = (x, y, z)` as one assignment per name or attribute where no later
    value reads an earlier name or the object of an earlier attribute (a tuple of more than three is
    built and unpacked otherwise)."""
    if len(targets) == 1 and isinstance(targets[0], ast.Tuple) and isinstance(value, ast.Tuple) \
            and len(targets[0].elts) == len(value.elts) and all(_named(t) for t in targets[0].elts):
        names = [_named(t) for t in targets[0].elts]
        reads = [{n.id for n in ast.walk(v) if isinstance(n, ast.Name)} for v in value.elts]
        if not any(names[i] in reads[j] for i in range(len(names)) for j in range(i + 1, len(names))):
            return [ast.Assign([t], v) for t, v in zip(targets[0].elts, value.elts)]
    return [ast.Assign(targets, value)]


def _named(target) -> str | None:
    """The name `target` assigns (`a`), or whose attribute it assigns (`a.b`)."""
    if isinstance(target, ast.Attribute):
        target = target.value
    return target.id if isinstance(target, ast.Name) else None


class driver:
    """A scalar driver, a method: compiled with every call to a law's float form that stands alone
    (`a, b = law.floats(...)`, `return law(...)`) written in place, so one trial's period pays no
    call per law (tracebacks name the driver's line of the call). An argument that is an attribute
    (`self.limit`) is read where the law reads it, so a driver passes plain values, never properties
    or calls that do something. It is compiled when first looked up, so a process that runs no trial
    does not pay for it (a real-time loop compiles them first: `compile_drivers`)."""

    def __init__(self, fn):
        if fn.__code__.co_freevars:
            raise TypeError(f"driver {fn.__qualname__}: a closure or super() cannot be recompiled")
        self.fn = fn

    def __set_name__(self, owner, name):
        self.owner, self.name = owner, name
        _DRIVERS.append(self)

    def __get__(self, obj, owner=None):
        compiled = _written_in_place(self.fn)
        setattr(self.owner, self.name, compiled)  # (looked up from now on as any method)
        return compiled if obj is None else compiled.__get__(obj, owner)


_DRIVERS: list[driver] = []  # every driver of the modules imported


def compile_drivers() -> None:
    """Every driver of the modules imported, compiled now (a few ms each): for a loop in real time,
    whose period cannot wait for one compiled at its first use."""
    for d in _DRIVERS:
        getattr(d.owner, d.name)  # (a compiled one is a plain function by now)


def _written_in_place(fn):
    tree = _WriteInPlace(fn.__globals__).visit(_own_tree(fn))  # (every node it writes has its place)
    namespace: dict = {}
    exec(compile(tree, fn.__code__.co_filename, "exec", _FLAGS, dont_inherit=True), fn.__globals__, namespace)
    compiled = namespace[fn.__name__]
    compiled.__qualname__, compiled.__doc__ = fn.__qualname__, fn.__doc__
    compiled.__defaults__, compiled.__kwdefaults__ = fn.__defaults__, fn.__kwdefaults__
    compiled.__wrapped__, compiled.written = fn, tree  # (the code it runs: ast.unparse it to read it)
    return compiled
