"""A small, safe evaluator of arithmetic expressions over named numbers.

Model files (``docs/models.md``, "Parameters") may write a numeric field as a string
such as ``"proximal * cos(radians(30))"``. The text is parsed with :mod:`ast` and only
a whitelist of node types is evaluated — numbers, names, ``+ - * / **``, unary
``+``/``-``, parentheses and calls of :data:`FUNCTIONS` — on floats, each
intermediate result checked to be finite. Nothing of the text is ever handed to
Python's ``eval``: no attribute access, indexing, comprehension, lambda or any call
other than the whitelist can run, and the text is bounded in length
(:data:`MAX_EXPRESSION`) and nesting (:data:`MAX_EXPRESSION_DEPTH`) before it is
parsed or walked.
"""

from __future__ import annotations

import ast
import math
from collections.abc import Callable, Mapping

from ._validation import MAX_ABS_ENTRY
from .errors import InputError

__all__ = [
    "CONSTANTS",
    "FUNCTIONS",
    "MAX_EXPRESSION",
    "MAX_EXPRESSION_DEPTH",
    "RESERVED",
    "ExpressionError",
    "evaluate",
]

#: Longest expression, in characters.
MAX_EXPRESSION = 500
#: Deepest nesting of operations and parentheses.
MAX_EXPRESSION_DEPTH = 32


def _sqrt(x: float) -> float:
    if x < 0:
        raise ValueError(f"sqrt of a negative number ({x!r})")
    return math.sqrt(x)


def _tan(x: float) -> float:
    return math.tan(x)


#: The functions an expression may call, with their number of arguments.
FUNCTIONS: dict[str, tuple[Callable[..., float], int]] = {
    "sqrt": (_sqrt, 1),
    "sin": (math.sin, 1),
    "cos": (math.cos, 1),
    "tan": (_tan, 1),
    "atan2": (math.atan2, 2),
    "radians": (math.radians, 1),
    "degrees": (math.degrees, 1),
}
#: The named constants.
CONSTANTS: dict[str, float] = {"pi": math.pi}
#: Names a parameter may not take.
RESERVED = frozenset(FUNCTIONS) | frozenset(CONSTANTS)


class ExpressionError(InputError):
    """An expression that cannot be evaluated; the message says why (the caller adds
    where)."""


_BINARY = {ast.Add: "+", ast.Sub: "-", ast.Mult: "*", ast.Div: "/", ast.Pow: "**"}
_UNARY = {ast.USub: "-", ast.UAdd: "+"}
_OTHER_OPS = {ast.FloorDiv: "'//'", ast.Mod: "'%'", ast.MatMult: "'@'", ast.LShift: "'<<'",
              ast.RShift: "'>>'", ast.BitOr: "'|'", ast.BitAnd: "'&'", ast.BitXor: "'^'",
              ast.Invert: "'~'", ast.Not: "'not'"}

#: Readable names of constructs that are refused.
_FORBIDDEN = {
    ast.Attribute: "attribute access ('.')",
    ast.Subscript: "indexing ('[...]')",
    ast.Lambda: "lambda",
    ast.ListComp: "a comprehension",
    ast.SetComp: "a comprehension",
    ast.DictComp: "a comprehension",
    ast.GeneratorExp: "a comprehension",
    ast.Compare: "a comparison",
    ast.BoolOp: "'and' / 'or'",
    ast.IfExp: "'if ... else'",
    ast.NamedExpr: "':='",
    ast.List: "a list",
    ast.Tuple: "a tuple",
    ast.Set: "a set",
    ast.Dict: "a dict",
    ast.JoinedStr: "an f-string",
    ast.Starred: "'*' unpacking",
    ast.Await: "'await'",
    ast.Yield: "'yield'",
    ast.YieldFrom: "'yield'",
}

_ALLOWED = ("numbers, parameter names, + - * / **, parentheses, pi and the functions "
            + ", ".join(FUNCTIONS))


def _construct(node: ast.AST) -> str:
    if isinstance(node, ast.BinOp | ast.UnaryOp):
        return f"the operator {_OTHER_OPS.get(type(node.op), type(node.op).__name__)}"
    return _FORBIDDEN.get(type(node), type(node).__name__)


def _check_depth(tree: ast.AST) -> None:
    """Refuse nesting beyond :data:`MAX_EXPRESSION_DEPTH` (walked without recursion)."""
    stack: list[tuple[ast.AST, int]] = [(tree, 0)]
    while stack:
        node, depth = stack.pop()
        if depth > MAX_EXPRESSION_DEPTH + 2:  # Expression and its body do not count
            raise ExpressionError(f"the expression is nested deeper than "
                                  f"{MAX_EXPRESSION_DEPTH} levels")
        stack.extend((child, depth + 1) for child in ast.iter_child_nodes(node))


def _finite(x: float, what: str) -> float:
    if not math.isfinite(x) or abs(x) > MAX_ABS_ENTRY:
        raise ExpressionError(f"{what} gives {x!r}, not a finite number (at most "
                              f"{MAX_ABS_ENTRY:.0e} in magnitude)")
    return x


def _eval(node: ast.AST, names: Mapping[str, float]) -> float:
    if isinstance(node, ast.Constant):
        v = node.value
        if isinstance(v, bool) or not isinstance(v, int | float):
            raise ExpressionError(f"{type(v).__name__} constant {v!r:.40} is not a number")
        try:
            return _finite(float(v), "a number")
        except OverflowError:
            raise ExpressionError("a number too large for a float") from None
    if isinstance(node, ast.Name):
        if node.id in names:
            return float(names[node.id])
        if node.id in CONSTANTS:
            return CONSTANTS[node.id]
        if node.id in FUNCTIONS:
            raise ExpressionError(f"{node.id} is a function; call it: {node.id}(...)")
        known = sorted(names)
        listed = ", ".join(known[:20]) + (f", … ({len(known) - 20} more)" if len(known) > 20
                                          else "")
        raise ExpressionError(f"unknown parameter {node.id[:60]!r}; "
                              + (f"the parameters are: {listed}" if known else
                                 "the file declares no [parameters]"))
    if isinstance(node, ast.UnaryOp) and type(node.op) in _UNARY:
        x = _eval(node.operand, names)
        return -x if isinstance(node.op, ast.USub) else x
    if isinstance(node, ast.BinOp) and type(node.op) in _BINARY:
        a, b = _eval(node.left, names), _eval(node.right, names)
        sym = _BINARY[type(node.op)]
        try:
            if sym == "+":
                r = a + b
            elif sym == "-":
                r = a - b
            elif sym == "*":
                r = a * b
            elif sym == "/":
                r = a / b
            else:
                r = math.pow(a, b)
        except ZeroDivisionError:
            raise ExpressionError("division by zero") from None
        except OverflowError:
            raise ExpressionError(f"{a!r:.12} {sym} {b!r:.12} overflows (too large for a "
                                  "float)") from None
        except ValueError:
            raise ExpressionError(f"{a!r:.12} ** {b!r:.12} is not a real number") from None
        return _finite(r, f"{a!r:.12} {sym} {b!r:.12}")
    if isinstance(node, ast.Call):
        fn = node.func
        if not isinstance(fn, ast.Name):
            raise ExpressionError(f"only the functions {', '.join(FUNCTIONS)} may be called; "
                                  f"got a call of {_construct(fn)}")
        if fn.id not in FUNCTIONS:
            raise ExpressionError(f"unknown function {fn.id[:60]!r}; expected one of: "
                                  f"{', '.join(FUNCTIONS)}")
        func, arity = FUNCTIONS[fn.id]
        if node.keywords or any(isinstance(a, ast.Starred) for a in node.args):
            raise ExpressionError(f"{fn.id}() takes plain arguments (no keywords or '*')")
        if len(node.args) != arity:
            raise ExpressionError(f"{fn.id}() takes {arity} argument"
                                  f"{'s' if arity > 1 else ''}; got {len(node.args)}")
        args = [_eval(a, names) for a in node.args]
        try:
            return _finite(func(*args), f"{fn.id}()")
        except (ValueError, OverflowError) as exc:
            raise ExpressionError(f"{fn.id}(): {exc}") from None
    raise ExpressionError(f"{_construct(node)} is not allowed in an expression; allowed: "
                          f"{_ALLOWED}")


def evaluate(text: str, names: Mapping[str, float] | None = None) -> float:
    """The value of an arithmetic expression over ``names``.

    Parameters
    ----------
    text : str
        At most :data:`MAX_EXPRESSION` characters: numbers, names of ``names``, ``pi``,
        ``+ - * / **``, unary ``+``/``-``, parentheses and calls of :data:`FUNCTIONS`.
    names : mapping of str to float, optional

    Returns
    -------
    float
        Finite, at most ``MAX_ABS_ENTRY`` in magnitude.

    Raises
    ------
    ExpressionError
        Text too long or nested too deeply, a syntax error, a construct outside the
        whitelist (its kind named), an unknown name or function, division by zero, an
        overflow or a non-real result.
    """
    names = {} if names is None else names
    if not isinstance(text, str):
        raise ExpressionError(f"an expression is a string; got {type(text).__name__}")
    if len(text) > MAX_EXPRESSION:
        raise ExpressionError(f"the expression is {len(text):,} characters long; at most "
                              f"{MAX_EXPRESSION}")
    if not text.strip():
        raise ExpressionError("an empty expression")
    try:
        tree = ast.parse(text.strip(), mode="eval")
    except SyntaxError as exc:
        raise ExpressionError(f"not a valid expression ({exc.msg})") from None
    except (ValueError, RecursionError, MemoryError):
        raise ExpressionError("not a valid expression") from None
    _check_depth(tree)
    return _eval(tree.body, names)
