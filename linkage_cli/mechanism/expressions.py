"""Safe arithmetic for mechanism files: numbers, ``pi``, ``+ - * /`` and parentheses.

A small recursive-descent parser; nothing is ever passed to ``eval``::

    expr   := term (("+" | "-") term)*
    term   := unary (("*" | "/") unary)*
    unary  := ("+" | "-") unary | atom
    atom   := NUMBER | "pi" | "(" expr ")"

Loop factors of the ``equation`` form take ``[-]name [(+|-) expr]`` or an expr.
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass

_TOKEN = re.compile(
    r"\s*(?:(?P<num>(?:\d+\.?\d*|\.\d+)(?:[eE][+-]?\d+)?)|(?P<name>[^\W\d]\w*)|(?P<op>[-+*/()]))"
)
MAX_LENGTH = 500


class ExpressionError(ValueError):
    """A malformed number expression; the message says what was expected."""


@dataclass(frozen=True)
class Token:
    kind: str  # "num", "name", "op", "end"
    text: str
    pos: int


def tokenize(text: str) -> list[Token]:
    if len(text) > MAX_LENGTH:
        raise ExpressionError(f"expression longer than {MAX_LENGTH} characters")
    tokens = []
    pos = 0
    while pos < len(text):
        if text[pos:].strip() == "":
            break
        m = _TOKEN.match(text, pos)
        if not m or m.end() == pos:
            bad = text[pos:].strip()[:1]
            raise ExpressionError(f"unexpected character {bad!r} in {text!r}")
        kind = m.lastgroup
        tokens.append(Token(kind, m.group(kind), m.start(kind)))
        pos = m.end()
    tokens.append(Token("end", "", len(text)))
    return tokens


class _Parser:
    def __init__(self, text: str, tokens: list[Token] | None = None):
        self.text = text
        self.tokens = tokens if tokens is not None else tokenize(text)
        self.i = 0
        self.depth = 0

    @property
    def peek(self) -> Token:
        return self.tokens[self.i]

    def take(self) -> Token:
        tok = self.tokens[self.i]
        self.i += 1
        return tok

    def expr(self) -> float:
        value = self.term()
        while self.peek.text in ("+", "-") and self.peek.kind == "op":
            op = self.take().text
            rhs = self.term()
            value = value + rhs if op == "+" else value - rhs
        return value

    def term(self) -> float:
        value = self.unary()
        while self.peek.text in ("*", "/") and self.peek.kind == "op":
            op = self.take().text
            rhs = self.unary()
            if op == "*":
                value *= rhs
            elif rhs == 0:
                raise ExpressionError(f"division by zero in {self.text!r}")
            else:
                value /= rhs
        return value

    def unary(self) -> float:
        if self.peek.kind == "op" and self.peek.text in ("+", "-"):
            sign = -1.0 if self.take().text == "-" else 1.0
            return sign * self.unary()
        return self.atom()

    def atom(self) -> float:
        tok = self.take()
        if tok.kind == "num":
            return float(tok.text)
        if tok.kind == "name":
            if tok.text == "pi":
                return math.pi
            raise ExpressionError(f"unknown name {tok.text!r} in {self.text!r} (only 'pi' is known)")
        if tok.text == "(":
            self.depth += 1
            if self.depth > 50:
                raise ExpressionError(f"parentheses nested too deeply in {self.text!r}")
            value = self.expr()
            if self.take().text != ")":
                raise ExpressionError(f"missing ')' in {self.text!r}")
            self.depth -= 1
            return value
        found = "the end" if tok.kind == "end" else repr(tok.text)
        raise ExpressionError(f"expected a number, 'pi' or '(' in {self.text!r}, found {found}")

    def finish(self, value: float) -> float:
        if self.peek.kind != "end":
            raise ExpressionError(f"unexpected {self.peek.text!r} in {self.text!r}")
        if not math.isfinite(value):
            raise ExpressionError(f"{self.text!r} is not a finite number")
        return value


#: a plain decimal number (the grammar's NUMBER with an optional sign), read by ``float``
_PLAIN = re.compile(r"\s*[-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][+-]?\d+)?\s*")


def evaluate(text: str) -> float:
    """The value of a number expression such as ``2*pi/3`` or ``180 - 35.5``.  A plain
    number is read by ``float`` (a sweep reads every number of every variant: the parser
    cost a tenth of a four-bar's solve); anything else by the parser."""
    if len(text) < 40 and _PLAIN.fullmatch(text):
        value = float(text)
        if math.isfinite(value):
            return value
    parser = _Parser(text)
    return parser.finish(parser.expr())


@dataclass(frozen=True)
class Argument:
    """A factor argument: ``sign*name + const`` (name None for a constant)."""

    name: str | None
    sign: int
    const: float


def parse_argument(text: str) -> Argument:
    """Parse ``[-]name [(+|-) expr]`` or a plain expression."""
    tokens = tokenize(text)
    i = 0
    sign = 1
    if tokens[0].kind == "op" and tokens[0].text in "+-" and tokens[1].kind == "name":
        sign = -1 if tokens[0].text == "-" else 1
        i = 1
    tok = tokens[i]
    if tok.kind == "name" and tok.text != "pi":
        rest = tokens[i + 1 :]
        if rest[0].kind == "end":
            return Argument(tok.text, sign, 0.0)
        if rest[0].kind == "op" and rest[0].text in "+-":
            parser = _Parser(text, rest)
            return Argument(tok.text, sign, parser.finish(parser.expr()))
        raise ExpressionError(
            f"expected '+' or '-' after {tok.text!r} in {text!r}, found {rest[0].text!r}"
        )
    return Argument(None, 1, evaluate(text))


_FACTOR = re.compile(r"\s*(?:·\s*)?(?P<kind>Rx|Rz|Tx|Tz)\s*\(")


@dataclass(frozen=True)
class ParsedFactor:
    kind: str  # Rx, Rz, Tx, Tz
    argument: Argument
    column: int  # 0-based offset of the factor in the text


def parse_equation(text: str) -> list[ParsedFactor]:
    """Split ``Rx(t1) Rz(4.5) · Tx(0.7) ... = I`` into factors."""
    body = text.strip()
    if re.search(r"=\s*I\s*$", body):
        body = re.sub(r"=\s*I\s*$", "", body)
    elif "=" in body:
        raise ExpressionError("an equation must end with '= I' (or leave it out)")
    factors = []
    pos = 0
    while body[pos:].strip():
        m = _FACTOR.match(body, pos)
        if not m:
            found = body[pos:].strip()[:12]
            raise ExpressionError(f"expected Rx(...), Rz(...), Tx(...) or Tz(...), found {found!r}")
        depth = 1
        j = m.end()
        while j < len(body) and depth:
            depth += {"(": 1, ")": -1}.get(body[j], 0)
            j += 1
        if depth:
            raise ExpressionError(f"missing ')' after {m.group('kind')}( in the equation")
        inner = body[m.end() : j - 1]
        try:
            arg = parse_argument(inner)
        except ExpressionError as exc:
            raise ExpressionError(f"in {m.group('kind')}({inner}): {exc}") from None
        factors.append(ParsedFactor(m.group("kind"), arg, m.start("kind")))
        pos = j
    if not factors:
        raise ExpressionError("the equation has no factors")
    return factors
