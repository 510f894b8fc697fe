"""The variants of a sweep: parameters (``--vary PATH=LO..HI:N``), their values on a grid
or a Latin hypercube, and the mechanism of one variant.

A PATH names a number of the mechanism file: keys joined by dots, list items by
``[i]`` (``loops[0].links[1].length``, ``joints.rocker.limits[1]``).  A variant
writes its values, in the file's units, into the file's composed YAML tree and
reads that tree as the loader reads any file (``spec``): its errors name the line
of the varied value in the file itself.
"""

from __future__ import annotations

import itertools
import re
from dataclasses import dataclass

import numpy as np
import yaml

from ..mechanism import spec
from ..mechanism.errors import UsageError
from ..mechanism.expressions import ExpressionError, evaluate
from ..mechanism.model import Mechanism

_FLOAT_TAG = "tag:yaml.org,2002:float"
_STEP = re.compile(r"\.?([^.\[\]]+)|\[(\d+)\]")


@dataclass(frozen=True)
class Parameter:
    """One ``--vary``: a PATH of the file and its range; ``count`` values on a grid (None
    when the variants are drawn at random)."""

    path: str
    low: float
    high: float
    count: int | None = None

    def grid(self) -> np.ndarray:
        """``count`` evenly spaced values from ``low`` to ``high`` (both included)."""
        return np.linspace(self.low, self.high, self.count or 1)


def parse_vary(text: str, grid: bool) -> Parameter:
    """``PATH=LO..HI:N`` (a grid of N values), or ``PATH=LO..HI`` when the variants are
    drawn (``--samples``); LO and HI are numbers or expressions (``-1.5``, ``2*pi``)."""
    path, sep, value_range = text.partition("=")
    path = path.strip()
    if not sep or not path:
        raise UsageError(f"--vary {text!r}: expected PATH=LO..HI" + (":N" if grid else ""))
    value_range, colon, count_text = value_range.partition(":")
    low_text, dots, high_text = value_range.partition("..")
    if not dots:
        raise UsageError(f"--vary {text!r}: expected a range LO..HI after '='")
    try:
        low, high = evaluate(low_text), evaluate(high_text)
    except ExpressionError as exc:
        raise UsageError(f"--vary {text!r}: {exc}") from None
    if not grid:
        if colon:
            raise UsageError(f"--vary {text!r}: with --samples the values are drawn; "
                             "write PATH=LO..HI without :N")
        return Parameter(path, low, high)
    if not colon:
        raise UsageError(f"--vary {text!r}: expected the number of values, PATH=LO..HI:N "
                         "(or --samples N to draw variants at random)")
    if not count_text.strip().isdigit() or int(count_text) < 1:
        raise UsageError(f"--vary {text!r}: N must be a whole number of values, 1 or more")
    count = int(count_text)
    if count > 1 and low == high:
        raise UsageError(f"--vary {text!r}: {count} values of an empty range")
    return Parameter(path, low, high, count)


def grid_values(parameters: list[Parameter]) -> np.ndarray:
    """Every combination of the parameters' grids, one row a variant (the last parameter
    varying fastest)."""
    axes = [p.grid() for p in parameters]
    return np.array(list(itertools.product(*axes)), dtype=float).reshape(-1, len(parameters))


def latin_hypercube(parameters: list[Parameter], samples: int, seed: int) -> np.ndarray:
    """``samples`` variants drawn so that each parameter's range, cut into ``samples``
    equal strata, has one value in each (a Latin hypercube), from ``seed``."""
    rng = np.random.default_rng(seed)
    columns = []
    for p in parameters:
        strata = (rng.permutation(samples) + rng.random(samples)) / samples
        columns.append(p.low + strata * (p.high - p.low))
    return np.column_stack(columns) if columns else np.zeros((samples, 0))


def split_path(path: str) -> list[str | int]:
    """``loops[0].links[1].length`` -> ['loops', 0, 'links', 1, 'length']."""
    steps: list[str | int] = []
    position = 0
    for match in _STEP.finditer(path):
        if match.start() != position:
            break
        key, index = match.groups()
        steps.append(int(index) if index is not None else key)
        position = match.end()
    if position != len(path) or not steps or isinstance(steps[0], int):
        raise UsageError(f"--vary {path!r}: expected keys joined by dots and list items as "
                         "[i], e.g. loops[0].links[1].length")
    return steps


def _number(text: str) -> bool:
    """Whether a scalar is a number or an expression of the format (``2*pi/3``)."""
    try:
        evaluate(text)
    except ExpressionError:
        return False
    return True


class Template:
    """A mechanism file composed once; ``mechanism(values)`` reads one variant of it."""

    def __init__(self, text: str, file: str, paths: list[str]):
        self.file = file
        self.paths = paths
        self.root = spec.compose(text, file)
        self.nodes = [self._scalar(path) for path in paths]

    def _scalar(self, path: str) -> yaml.ScalarNode:
        """The number at ``path`` (a usage error naming the nearest key where there is none)."""
        node = self.root
        walked = ""
        for step in split_path(path):
            if isinstance(step, int):
                if not isinstance(node, yaml.SequenceNode) or step >= len(node.value):
                    size = len(node.value) if isinstance(node, yaml.SequenceNode) else 0
                    raise UsageError(f"--vary {path}: {walked or 'the file'} has no item "
                                     f"[{step}] ({size} items)" if size else
                                     f"--vary {path}: {walked or 'the file'} is not a list")
                node = node.value[step]
                walked += f"[{step}]"
                continue
            if not isinstance(node, yaml.MappingNode):
                raise UsageError(f"--vary {path}: {walked or 'the file'} is not a mapping "
                                 f"(no key {step!r})")
            keys = {k.value: v for k, v in node.value if isinstance(k, yaml.ScalarNode)}
            if step not in keys:
                hint = spec.suggest(step, list(keys))
                raise UsageError(f"--vary {path}: {walked or 'the file'} has no key {step!r}"
                                 + (f": {hint}" if hint else
                                    f"; its keys are {', '.join(map(str, keys)) or 'none'}"))
            node = keys[step]
            walked += f".{step}" if walked else step
        if not isinstance(node, yaml.ScalarNode) or node.tag in (
                "tag:yaml.org,2002:bool", "tag:yaml.org,2002:null") or not _number(node.value):
            line = node.start_mark.line + 1
            raise UsageError(f"--vary {path}: {self.file} line {line} holds "
                             f"{spec.kind(node)}, not a number")
        return node

    def mechanism(self, values) -> Mechanism:
        """The variant with these values (file units) at the paths, validated as a file."""
        for node, value in zip(self.nodes, values):
            node.value = repr(float(value))
            node.tag = _FLOAT_TAG
        return spec.read(self.root, self.file)
