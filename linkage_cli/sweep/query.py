"""``--where``: a condition on the columns of a sweep's table, read without ``eval``.

The condition is Python's expression syntax restricted to comparisons (``<``,
``<=``, ``>``, ``>=``, ``==``, ``!=``, chained), ``and``, ``or``, ``not``,
arithmetic (``+ - * / abs()``), numbers, ``true``/``false`` and column names as
written in the table (``rocker.span``, ``crank.full``,
``loops[0].links[1].length``).  It is parsed by ``ast`` and interpreted node by
node: nothing of it is executed as code.  An empty cell (a variant in error, an
undecided verdict) makes the term of ``and``/``or`` that holds it false, ``not``
included: a variant in error never meets a condition because of what it lacks.

"Best first": the rows are sorted by the first comparison of a column with a
number, the largest values first for ``>``/``>=`` and the smallest first for
``<``/``<=`` (the variants with most margin), then by variant number.
"""

from __future__ import annotations

import ast
import operator

from ..mechanism import spec
from ..mechanism.errors import UsageError

_COMPARE = {ast.Lt: operator.lt, ast.LtE: operator.le, ast.Gt: operator.gt,
            ast.GtE: operator.ge, ast.Eq: operator.eq, ast.NotEq: operator.ne}
_ARITHMETIC = {ast.Add: operator.add, ast.Sub: operator.sub, ast.Mult: operator.mul,
               ast.Div: operator.truediv}
_CONSTANTS = {"true": True, "false": False, "True": True, "False": False}


class Missing(Exception):
    """An empty cell took part: the condition does not hold for this row."""


class Condition:
    """A parsed ``--where`` over the columns ``columns``."""

    def __init__(self, text: str, columns: list[str]):
        self.text = text
        self.columns = {_normal(c): c for c in columns if _parses(c)}
        try:
            self.tree = ast.parse(text.strip(), mode="eval").body
        except SyntaxError as exc:
            raise UsageError(f"--where {text!r}: not a condition ({exc.msg})") from None
        self._check(self.tree)

    def _column(self, node) -> str | None:
        """The column a name, attribute or item node spells, if it spells one."""
        if isinstance(node, (ast.Name, ast.Attribute, ast.Subscript)):
            return self.columns.get(ast.unparse(node))
        return None

    def _check(self, node) -> None:
        """Refuse any node outside the grammar, and names that are not columns."""
        if self._column(node) is not None:
            return
        if isinstance(node, (ast.Name, ast.Attribute, ast.Subscript)):
            name = ast.unparse(node)
            if isinstance(node, ast.Name) and name in _CONSTANTS:
                return
            hint = spec.suggest(name, list(self.columns))
            raise UsageError(f"--where {self.text!r}: no column {name!r}" +
                             (f": {hint}" if hint else ""))
        if isinstance(node, ast.Constant) and isinstance(node.value, (int, float, bool)):
            return
        if isinstance(node, ast.BoolOp) or (isinstance(node, ast.UnaryOp) and isinstance(
                node.op, (ast.Not, ast.USub, ast.UAdd))):
            for child in (node.values if isinstance(node, ast.BoolOp) else [node.operand]):
                self._check(child)
            return
        if isinstance(node, ast.Compare) and all(type(op) in _COMPARE for op in node.ops):
            for child in [node.left, *node.comparators]:
                self._check(child)
            return
        if isinstance(node, ast.BinOp) and type(node.op) in _ARITHMETIC:
            self._check(node.left)
            self._check(node.right)
            return
        if (isinstance(node, ast.Call) and isinstance(node.func, ast.Name)
                and node.func.id == "abs" and len(node.args) == 1 and not node.keywords):
            self._check(node.args[0])
            return
        raise UsageError(f"--where {self.text!r}: {ast.unparse(node)!r} is not allowed "
                         "(comparisons, and/or/not, + - * /, abs(), numbers and column names)")

    def holds(self, row: dict) -> bool:
        """Whether the condition is true of ``row`` (false where an empty cell takes part)."""
        try:
            return bool(self._value(self.tree, row))
        except (Missing, ZeroDivisionError, TypeError):
            return False

    def _value(self, node, row: dict):
        column = self._column(node)
        if column is not None:
            value = row.get(column)
            if value is None:
                raise Missing(column)
            return value
        if isinstance(node, ast.Name):
            return _CONSTANTS[node.id]
        if isinstance(node, ast.Constant):
            return node.value
        if isinstance(node, ast.BoolOp):
            values = (self._truth(v, row) for v in node.values)
            return all(values) if isinstance(node.op, ast.And) else any(values)
        if isinstance(node, ast.UnaryOp):
            if isinstance(node.op, ast.Not):
                return not self._value(node.operand, row)  # not of an empty cell is empty
            value = self._value(node.operand, row)
            return -value if isinstance(node.op, ast.USub) else +value
        if isinstance(node, ast.Compare):
            left = self._value(node.left, row)
            for op, right_node in zip(node.ops, node.comparators):
                right = self._value(right_node, row)
                if not _COMPARE[type(op)](left, right):
                    return False
                left = right
            return True
        if isinstance(node, ast.BinOp):
            return _ARITHMETIC[type(node.op)](self._value(node.left, row),
                                             self._value(node.right, row))
        return abs(self._value(node.args[0], row))  # abs(), the one call _check admits

    def _truth(self, node, row: dict) -> bool:
        """A term of and/or: an empty cell makes the term false (not the whole)."""
        try:
            return bool(self._value(node, row))
        except Missing:
            return False

    def ranking(self) -> tuple[str, bool] | None:
        """(column, descending) of the first comparison of a column with a number."""
        for node in ast.walk(self.tree):
            if not isinstance(node, ast.Compare):
                continue
            left, op, right = node.left, node.ops[0], node.comparators[0]
            for column_node, other, flipped in ((left, right, False), (right, left, True)):
                column = self._column(column_node)
                if column is not None and isinstance(other, ast.Constant):
                    greater = isinstance(op, (ast.Gt, ast.GtE))
                    if isinstance(op, (ast.Gt, ast.GtE, ast.Lt, ast.LtE)):
                        return column, greater != flipped
        return None

    def select(self, rows: list[dict]) -> list[dict]:
        """The rows where the condition holds, best first."""
        chosen = [r for r in rows if self.holds(r)]
        rank = self.ranking()
        if rank is None:
            return chosen
        column, descending = rank
        sign = -1.0 if descending else 1.0
        return sorted(chosen, key=lambda r: (r[column] is None,
                                             sign * float(r[column] or 0), r["variant"]))


def _normal(column: str) -> str:
    return ast.unparse(ast.parse(column, mode="eval").body)


def _parses(column: str) -> bool:
    try:
        ast.parse(column, mode="eval")
    except SyntaxError:
        return False
    return True
