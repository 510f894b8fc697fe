"""Mechanism files (YAML) -> model, validated once, with the line of every problem.

The only module that imports yaml.  Files are read with the safe loader's
parser and composer only (libyaml's where PyYAML has it) (no object construction); aliases, custom tags,
very deep nesting and huge files are refused before anything is built.

Its length (a little over 500 lines) is the format's: one reader class walks the
whole tree, and every key's check sits beside the key it checks, with its line.
"""

from __future__ import annotations

import math
import re
from pathlib import Path

import yaml

from ..geometry.arcs import TAU, ArcSet, IntervalSet
from . import compound
from .errors import MechanismFileError
from .expressions import ExpressionError, evaluate, parse_equation
from .model import Expectations, Joint, JointExpectation, Loop, LoopFactor, Mechanism

MAX_BYTES = 1 << 20
MAX_DEPTH = 32
MAX_EVENTS = 200_000
STANDARD_TAGS = {
    None, "!",
    *(f"tag:yaml.org,2002:{t}" for t in ("str", "int", "float", "bool", "null", "map", "seq")),
}
TOP_KEYS = ("name", "units", "description", "joints", "loops", "expect")
JOINT_KEYS = ("type", "limits", "forbidden", "display", "cone", "axes")
JOINT_TYPES = ("revolute", "prismatic", "spherical", "universal")
#: the ways a revolute joint's angles may be shown (``Joint.display``)
DISPLAYS = ("positive", "signed")
LOOP_KEYS = ("name", "links", "equation")
ENTRY_KEYS = ("joint", "angle", "offset", "length", "twist", "slide")
EXPECT_KEYS = ("assembles", "joints", "witness")
ASSERTION_KEYS = ("full", "covers", "within", "reaches")
#: an angle beyond this many turns is refused (``_Reader.check_representable``)
MAX_TURNS = 1000
#: lengths and offsets spanning more than this are refused (``_Reader.check_sizes``)
MAX_LENGTH_RATIO = 1e9
#: a revolute window narrower than this many degrees, with values below 2*pi, in a
#: degree file is warned about as radians-looking (``_Reader.check_arc``)
RADIAN_LOOKING = 5.0
#: libyaml's parser where PyYAML was built with it (the same events and marks in a
#: tenth of the time: 0.4 ms instead of 5 ms for the spherical four-bar), else PyYAML's
#: own; a file libyaml refuses is read again by PyYAML's, whose messages say more
LOADER = getattr(yaml, "CSafeLoader", yaml.SafeLoader)


def load(path: str | Path) -> Mechanism:
    """Read and validate a mechanism file."""
    path = Path(path)
    name = str(path)
    try:
        data = path.read_bytes()
    except OSError as exc:
        raise MechanismFileError(name, f"cannot read the file ({exc.strerror})") from None
    if len(data) > MAX_BYTES:
        raise MechanismFileError(name, f"the file is larger than {MAX_BYTES} bytes")
    try:
        text = data.decode("utf-8")
    except UnicodeDecodeError:
        raise MechanismFileError(name, "the file is not UTF-8 text") from None
    return loads(text, name)


def loads(text: str, file: str = "<string>") -> Mechanism:
    """Validate a mechanism given as YAML text (``file`` names it in messages)."""
    return read(compose(text, file), file)


def read(root: yaml.Node, file: str) -> Mechanism:
    """Validate a composed YAML tree (``compose``) as a mechanism."""
    return _Reader(file).mechanism(root)


def compose(text: str, file: str, loader=LOADER) -> yaml.Node:
    """The file's node tree (lines and columns kept), refused with its line when it is
    not plain YAML within the limits above."""
    try:
        depth = 0
        for count, event in enumerate(yaml.parse(text, Loader=loader)):
            mark = event.start_mark
            if count > MAX_EVENTS:
                raise _refuse(file, "the file has too many YAML nodes", mark)
            if isinstance(event, yaml.AliasEvent) or getattr(event, "anchor", None):
                raise _refuse(file, "YAML anchors and aliases are not allowed", mark,
                              "write each value out")
            tag = getattr(event, "tag", None)
            if isinstance(event, (yaml.ScalarEvent, yaml.CollectionStartEvent)) and (
                tag not in STANDARD_TAGS
            ):
                raise _refuse(file, f"YAML tag {tag!r} is not allowed", mark,
                              "mechanism files hold plain mappings, lists and scalars")
            if isinstance(event, yaml.CollectionStartEvent):
                depth += 1
                if depth > MAX_DEPTH:
                    raise _refuse(file, f"nesting deeper than {MAX_DEPTH} levels", mark)
            elif isinstance(event, yaml.CollectionEndEvent):
                depth -= 1
        root = yaml.compose(text, Loader=loader)
    except yaml.YAMLError as exc:
        if loader is not yaml.SafeLoader:
            return compose(text, file, yaml.SafeLoader)
        raise _syntax_error(file, exc) from None
    if root is None:
        raise MechanismFileError(file, "the file is empty", "", None, None,
                                 "expected a mapping with 'name', 'joints' and 'loops'")
    return root


def _syntax_error(file: str, exc: yaml.YAMLError) -> MechanismFileError:
    """PyYAML's complaint as the file's error, with its line and column."""
    if isinstance(exc, yaml.MarkedYAMLError):
        mark = exc.problem_mark or exc.context_mark
        problem = exc.problem or exc.context or "invalid YAML"
        return MechanismFileError(file, f"YAML syntax error: {problem}", "",
                                  mark.line + 1 if mark else None,
                                  mark.column + 1 if mark else None)
    return MechanismFileError(file, f"YAML error: {exc}")


def _refuse(file: str, problem: str, mark, hint: str = "") -> MechanismFileError:
    return MechanismFileError(file, problem, "", mark.line + 1, mark.column + 1, hint)


def suggest(word: str, choices) -> str:
    """``did you mean 'x'?`` for the nearest choice (short names like t1/t2 differ by 0.5)."""
    import difflib

    close = difflib.get_close_matches(word, list(choices), n=1, cutoff=0.5)
    return f"did you mean {close[0]!r}?" if close else ""


class _Reader:
    """Walks the composed node tree; every error names file, path, line, column."""

    def __init__(self, file: str):
        self.file = file
        self.units = "deg"
        self.warnings: list[str] = []
        self.sizes: list[tuple[float, yaml.Node, str]] = []  # nonzero lengths and offsets
        self.compounds: dict[str, str] = {}  # spherical and universal joints: name -> type
        self.idle: dict[str, str] = {}  # held revolute (``compound``) -> the note saying why

    # -- primitives --------------------------------------------------------

    def error(self, node: yaml.Node, problem: str, where: str, hint: str = ""):
        mark = node.start_mark
        return MechanismFileError(self.file, problem, where, mark.line + 1, mark.column + 1, hint)

    def mapping(self, node, where: str, allowed) -> dict[str, tuple[yaml.Node, yaml.Node]]:
        if not isinstance(node, yaml.MappingNode):
            raise self.error(node, f"expected a mapping, found {kind(node)}", where)
        out: dict[str, tuple[yaml.Node, yaml.Node]] = {}
        for key, value in node.value:
            if not isinstance(key, yaml.ScalarNode):
                raise self.error(key, "expected a plain key", where)
            name = key.value
            if allowed is not None and name not in allowed:
                raise self.error(key, f"unknown key {name!r}", where,
                                 suggest(name, allowed) or f"expected one of {', '.join(allowed)}")
            if name in out:
                raise self.error(key, f"duplicate key {name!r}", where)
            out[name] = (key, value)
        return out

    def sequence(self, node, where: str) -> list[yaml.Node]:
        if not isinstance(node, yaml.SequenceNode):
            raise self.error(node, f"expected a list, found {kind(node)}", where)
        return list(node.value)

    def string(self, node, where: str) -> str:
        if not isinstance(node, yaml.ScalarNode) or node.tag != "tag:yaml.org,2002:str":
            raise self.error(node, f"expected text, found {kind(node)}", where)
        return node.value

    def boolean(self, node, where: str) -> bool:
        if not isinstance(node, yaml.ScalarNode) or node.tag != "tag:yaml.org,2002:bool":
            raise self.error(node, f"expected true or false, found {kind(node)}", where)
        return node.value.lower() in ("true", "yes", "on")

    def number(self, node, where: str, angle: bool = False) -> float:
        """A number or expression; angles are converted from the file's units."""
        if not isinstance(node, yaml.ScalarNode) or node.tag in (
            "tag:yaml.org,2002:bool", "tag:yaml.org,2002:null",
        ):
            raise self.error(node, f"expected a number, found {kind(node)}", where)
        try:
            value = evaluate(node.value)
        except ExpressionError as exc:
            raise self.error(node, f"invalid number {node.value!r}", where, str(exc)) from None
        self.check_representable(node, value, where, angle)
        if angle:
            self.check_pi(node, node.value, where)
            return self.to_radians(value)
        return value

    def check_representable(self, node, value: float, where: str, angle: bool) -> None:
        """Refuse an angle beyond MAX_TURNS turns: its spacing of doubles nears the solver's
        1e-9 rad (``expressions`` refuses numbers that are not finite)."""
        if angle and abs(self.to_radians(value)) > MAX_TURNS * TAU:
            raise self.error(node, f"angle {node.value} is more than {MAX_TURNS} turns", where,
                             "write it modulo a full turn (doubles that large are spaced "
                             f"{math.ulp(self.to_radians(value)):.1g} rad apart)")

    def record_size(self, node, value: float, where: str) -> None:
        """Note a length or offset for ``check_sizes``."""
        if value != 0.0:
            self.sizes.append((abs(value), node, where))

    def check_sizes(self) -> None:
        """Refuse lengths and offsets spanning more than MAX_LENGTH_RATIO: a witness
        closes to 1e-9 of the largest, which cannot tell the smallest from 0."""
        if not self.sizes:
            return
        small = min(self.sizes, key=lambda item: item[0])
        large = max(self.sizes, key=lambda item: item[0])
        if large[0] > MAX_LENGTH_RATIO * small[0]:
            raise self.error(small[1], f"length {small[0]:g} in {small[2]} is less than "
                             f"1/{MAX_LENGTH_RATIO:.0e} of the largest, {large[0]:g} "
                             f"(line {large[1].start_mark.line + 1})", small[2],
                             "closure is verified to 1e-9 of the largest length; write 0 for a "
                             "length that vanishes, or use units in which both are represented")

    def check_pi(self, node, text: str, where: str) -> None:
        if self.units == "deg" and mentions_pi(text):
            line = node.start_mark.line + 1
            self.warnings.append(
                f"{self.file}: 'pi' in an angle of a degree file in {where} (line {line}): "
                f"it means {math.pi:.5f} degrees; write 180 or set 'units: rad'"
            )

    def to_radians(self, value: float) -> float:
        return math.radians(value) if self.units == "deg" else value

    def pair(self, node, where: str, angle: bool) -> tuple[float, float]:
        items = self.sequence(node, where)
        if len(items) != 2:
            raise self.error(node, f"expected [lo, hi] (two numbers), found {len(items)} items",
                             where)
        return (self.number(items[0], where, angle), self.number(items[1], where, angle))

    def arc(self, node, where: str, limits: bool = False) -> ArcSet:
        """An arc ``[lo, hi]``; of a joint's ``limits`` (or ``forbidden``), checked for a
        likely misreading (``check_arc``; an ``expect`` arc says what it means)."""
        lo, hi = self.pair(node, where, angle=True)
        if limits:
            self.check_arc(node, lo, hi, where)
        if hi - lo >= TAU:
            return ArcSet.full()
        return ArcSet.closed(lo, hi)

    def check_arc(self, node, lo: float, hi: float, where: str) -> None:
        """Warn (one line, with the file's line) where limits are likely misread: a span
        of more than a full turn (the joint is then unlimited), a reversed pair read as an
        arc through 0 of more than a half turn, and in a degree file a window of under
        RADIAN_LOOKING degrees whose values look like radians."""
        line = node.start_mark.line + 1
        shown = f"[{_text(node.value[0])}, {_text(node.value[1])}]"
        unit = "°" if self.units == "deg" else " rad"
        span = hi - lo if hi >= lo else TAU - (lo - hi) % TAU

        def size(angle: float) -> str:
            return f"{math.degrees(angle):.4g}°" if self.units == "deg" else f"{angle:.4g} rad"

        if hi - lo > TAU:
            problem = f"spans {size(hi - lo)} (more than a full turn): the joint is read as unlimited"
        elif lo > hi and span > math.pi:
            problem = (f"is reversed: read as the {size(span)} arc counter-clockwise "
                       f"from {_text(node.value[0])}{unit} through 0; write "
                       f"[{_text(node.value[1])}, {_text(node.value[0])}] for the other arc")
        elif (self.units == "deg" and 0 < hi - lo < math.radians(RADIAN_LOOKING)
              and max(abs(lo), abs(hi)) <= math.radians(TAU)):
            problem = (f"is a window of {math.degrees(hi - lo):.3g}°: its values look like "
                       "radians; set 'units: rad' if they are")
        else:
            return
        self.warnings.append(f"{self.file}: limits {shown} in {where} (line {line}) {problem}")

    def ranges(self, node, where: str, kind: str) -> ArcSet | IntervalSet:
        """``[lo, hi]``, or a union ``[[lo, hi], [lo, hi], ...]``: arcs of a revolute joint
        (``arc``), intervals of a prismatic one (``interval``)."""
        items = self.sequence(node, where)

        def one(item, at: str):
            return self.arc(item, at, limits=True) if kind == "revolute" else self.interval(item, at)

        if items and isinstance(items[0], yaml.SequenceNode):
            union = ArcSet.empty() if kind == "revolute" else IntervalSet.empty()
            for k, item in enumerate(items):
                union = union | one(item, f"{where}[{k}]")
            return union
        return one(node, where)

    def interval(self, node, where: str) -> IntervalSet:
        lo, hi = self.pair(node, where, angle=False)
        if lo > hi:
            raise self.error(node, f"expected lo <= hi for a prismatic range, found [{lo}, {hi}]",
                             where)
        return IntervalSet.closed(lo, hi)

    # -- structure ---------------------------------------------------------

    def mechanism(self, root) -> Mechanism:
        top = self.mapping(root, "the file", TOP_KEYS)
        for required in ("name", "joints", "loops"):
            if required not in top:
                raise self.error(root, f"missing key {required!r}", "the file",
                                 "a mechanism needs 'name', 'joints' and 'loops'")
        if "units" in top:
            units = self.string(top["units"][1], "units")
            if units not in ("deg", "rad"):
                raise self.error(top["units"][1], f"unknown units {units!r}", "units",
                                 "expected 'deg' or 'rad'")
            self.units = units
        name = self.string(top["name"][1], "name")
        description = self.string(top["description"][1], "description") if (
            "description" in top) else ""
        joints = self.joints(top["joints"][1])
        loops = self.loops(top["loops"][1], joints)
        for held in self.idle:
            if joints[held].limited:
                raise self.error(top["joints"][1], f"joint {held!r} has limits, but it is the "
                                 "idle spin of a rod between two ball joints", "joints",
                                 "remove its limits: the spin moves nothing")
            del joints[held]
        self.check_all_used(top["joints"][1], joints, loops)
        self.check_sizes()
        expect = self.expect(top["expect"][1], joints) if "expect" in top else None
        return Mechanism(name, self.file, self.units, tuple(joints.values()), tuple(loops),
                         description, expect, tuple(self.warnings), tuple(self.idle.values()))

    def joints(self, node) -> dict[str, Joint]:
        entries = self.mapping(node, "joints", None)
        if not entries:
            raise self.error(node, "no joints declared", "joints",
                             "declare every joint variable, e.g. 't1: {}'")
        out = {}
        for name, (key, value) in entries.items():
            where = f"joints.{name}"
            if not name.isidentifier() or name == "pi":
                raise self.error(key, f"invalid joint name {name!r}", "joints",
                                 "expected a letter (any alphabet) or _ followed by letters, "
                                 "digits or _")
            fields = {} if (isinstance(value, yaml.ScalarNode) and value.tag.endswith("null")) \
                else self.mapping(value, where, JOINT_KEYS)
            kind = "revolute"
            if "type" in fields:
                kind = self.string(fields["type"][1], f"{where}.type")
                if kind not in JOINT_TYPES:
                    raise self.error(fields["type"][1], f"unknown joint type {kind!r}",
                                     f"{where}.type", suggest(kind, JOINT_TYPES)
                                     or "expected " + ", ".join(map(repr, JOINT_TYPES)))
            if kind in compound.MEMBERS:
                for member in compound.read_joint(self, name, kind, fields, where, key):
                    if member.name in entries or member.name in out:
                        raise self.error(key, f"joint {member.name!r} is declared twice", where,
                                         f"the {kind} joint {name!r} names its revolutes "
                                         f"{name}_1, {name}_2, ...: rename one of them")
                    out[member.name] = member
                continue
            for extra in ("cone", "axes"):
                if extra in fields:
                    raise self.error(fields[extra][0], f"'{extra}' applies to spherical and "
                                     "universal joints only", where)
            limits, display = self.joint_range(fields, where, kind)
            out[name] = Joint(name, kind, limits, key.start_mark.line + 1, display)
        return out

    def joint_range(self, fields, where: str, kind: str) -> tuple[ArcSet | IntervalSet, str]:
        """A joint's (or a compound joint's axis's) limits less its forbidden ranges, and
        its display."""
        limits = ArcSet.full() if kind == "revolute" else IntervalSet.real_line()
        if "limits" in fields:
            limits = self.ranges(fields["limits"][1], f"{where}.limits", kind)
        if "forbidden" in fields:
            limits = limits - self.ranges(fields["forbidden"][1], f"{where}.forbidden", kind)
        display = "positive"
        if "display" in fields:
            display = self.string(fields["display"][1], f"{where}.display")
            if display not in DISPLAYS or kind != "revolute":
                raise self.error(fields["display"][1], f"unknown display {display!r}"
                                 if display not in DISPLAYS else
                                 "display applies to revolute joints only",
                                 f"{where}.display", "expected 'positive' (0 to 360°) or "
                                 "'signed' (-180 to 180°)")
        return limits, display

    def loops(self, node, joints: dict[str, Joint]) -> list[Loop]:
        items = self.sequence(node, "loops")
        if not items:
            raise self.error(node, "no loops", "loops", "a mechanism needs at least one loop")
        loops = []
        for i, item in enumerate(items):
            where = f"loops[{i}]"
            fields = self.mapping(item, where, LOOP_KEYS)
            name = self.string(fields["name"][1], f"{where}.name") if "name" in fields \
                else f"loop{i + 1}"
            if ("links" in fields) == ("equation" in fields):
                raise self.error(item, "expected exactly one of 'links' or 'equation'", where)
            if "links" in fields:
                factors = self.links(fields["links"][1], f"{where}.links", joints)
            else:
                factors = self.equation(fields["equation"][1], f"{where}.equation", joints)
            loop = Loop(name, tuple(factors), item.start_mark.line + 1)
            if not loop.joints:
                raise self.error(item, "the loop has no joints", where,
                                 "a loop needs at least one joint variable")
            loops.append(loop)
        return loops

    def joint_ref(self, node, where: str, joints, seen: set) -> tuple[str, int]:
        text = self.string(node, where).strip()
        sign = -1 if text.startswith("-") else 1
        name = text.lstrip("-").strip()
        self.check_joint(node, name, where, joints, seen)
        return name, sign

    def check_joint(self, node, name: str, where: str, joints, seen: set) -> None:
        if name not in joints and name not in self.compounds:
            raise self.error(node, f"undeclared joint {name!r}", where,
                             suggest(name, [*joints, *self.compounds])
                             or "declare it under 'joints'")
        if name in seen:
            raise self.error(node, f"joint {name!r} used twice in one loop", where,
                             "a joint appears at most once in each loop")
        seen.add(name)

    def links(self, node, where: str, joints) -> list[LoopFactor]:
        entries = self.sequence(node, where)
        if not entries:
            raise self.error(node, "no links", where)
        seen: set[str] = set()
        parsed = []
        for i, entry in enumerate(entries):
            at = f"{where}[{i}]"
            fields = self.mapping(entry, at, ENTRY_KEYS)
            name, sign = (None, 1)
            if "joint" in fields:
                name, sign = self.joint_ref(fields["joint"][1], f"{at}.joint", joints, seen)
            val = {k: self.number(fields[k][1], f"{at}.{k}", angle=k in ("angle", "twist"))
                   for k in ("angle", "offset", "length", "twist") if k in fields}
            parsed.append((at, fields, name, sign, val))
        factors: list[LoopFactor] = []
        for i, (at, fields, name, sign, val) in enumerate(parsed):
            if name in self.compounds:
                factors += compound.read_link(self, parsed[i - 1], at, fields, name, sign, val)
                continue
            slide = "axis"
            if "slide" in fields:
                slide = self.string(fields["slide"][1], f"{at}.slide")
                if slide not in ("axis", "length"):
                    raise self.error(fields["slide"][1], f"unknown slide {slide!r}", f"{at}.slide",
                                     "expected 'axis' or 'length'")
                if name is None or joints[name].revolute:
                    raise self.error(fields["slide"][0], "'slide' only applies to a prismatic joint",
                                     at)
            for k in ("offset", "length"):
                if k in val:
                    self.record_size(fields[k][1], val[k], f"{at}.{k}")
            kind = joints[name].type if name else None
            angle, offset = val.get("angle", 0.0), val.get("offset", 0.0)
            length, twist = val.get("length", 0.0), val.get("twist", 0.0)
            factors += [
                LoopFactor("Rx", angle, name if kind == "revolute" else None, sign),
                LoopFactor("Tx", offset, name if kind == "prismatic" and slide == "axis" else None,
                           sign),
                LoopFactor("Tz", length, name if kind == "prismatic" and slide == "length"
                           else None, sign),
                LoopFactor("Rz", twist),
            ]
        return factors

    def equation(self, node, where: str, joints) -> list[LoopFactor]:
        text = self.string(node, where)
        try:
            parsed = parse_equation(text)
        except ExpressionError as exc:
            raise self.error(node, "invalid equation", where, str(exc)) from None
        seen: set[str] = set()
        factors = []
        for f in parsed:
            arg = f.argument
            angle = f.kind in ("Rx", "Rz")
            self.check_representable(node, arg.const, where, angle)
            const = self.to_radians(arg.const) if angle else arg.const
            if not angle:
                self.record_size(node, const, where)
            if angle and "pi" in text:
                self.check_pi(node, text, where)
            if arg.name is not None:
                self.check_joint(node, arg.name, where, joints, seen)
                if arg.name in self.compounds:
                    raise self.error(node, f"{self.compounds[arg.name]} joint {arg.name!r} in an "
                                     "equation", where, "write it in 'links', or its revolutes "
                                     f"{arg.name}_1, {arg.name}_2, ... here")
                joint = joints[arg.name]
                if f.kind == "Rz":
                    raise self.error(node, f"joint {arg.name!r} inside Rz(...)", where,
                                     "joint variables enter as Rx (revolute) or Tx/Tz (prismatic)")
                if joint.revolute != (f.kind == "Rx"):
                    expected = "Rx(...)" if joint.revolute else "Tx(...) or Tz(...)"
                    raise self.error(node, f"{joint.type} joint {arg.name!r} inside {f.kind}(...)",
                                     where, f"a {joint.type} joint enters as {expected}")
            factors.append(LoopFactor(f.kind, const, arg.name, arg.sign))
        return factors

    def check_all_used(self, node, joints: dict[str, Joint], loops: list[Loop]) -> None:
        used = {q for loop in loops for q in loop.joints}
        entries = self.mapping(node, "joints", None)
        for name in joints:
            if name not in used:
                declared = name if name in entries else name.rpartition("_")[0]  # a compound's
                raise self.error(entries[declared][0], f"joint {declared!r} is declared but no "
                                 "loop uses it", "joints", "remove it or use it in a loop")

    def expect(self, node, joints: dict[str, Joint]) -> Expectations:
        fields = self.mapping(node, "expect", EXPECT_KEYS)
        assembles = witness = None
        a_line = w_line = 0
        if "assembles" in fields:
            assembles = self.boolean(fields["assembles"][1], "expect.assembles")
            a_line = fields["assembles"][0].start_mark.line + 1
        if "witness" in fields:
            witness = self.boolean(fields["witness"][1], "expect.witness")
            w_line = fields["witness"][0].start_mark.line + 1
        items: list[JointExpectation] = []
        if "joints" in fields:
            for name, (key, value) in self.mapping(fields["joints"][1], "expect.joints",
                                                   None).items():
                if name not in joints:
                    raise self.error(key, f"unknown joint {name!r}", "expect.joints",
                                     suggest(name, joints) or "expected a joint from 'joints'")
                items += self.assertions(value, joints[name])
        return Expectations(assembles, a_line, witness, w_line, tuple(items),
                            node.start_mark.line + 1)

    def assertions(self, node, joint: Joint) -> list[JointExpectation]:
        where = f"expect.joints.{joint.name}"
        out = []
        for kind, (key, value) in self.mapping(node, where, ASSERTION_KEYS).items():
            at = f"{where}.{kind}"
            line = key.start_mark.line + 1
            if kind == "full":
                parsed: object = self.boolean(value, at)
            elif kind == "reaches":
                parsed = self.number(value, at, angle=joint.revolute)
            else:
                parsed = self.arc(value, at) if joint.revolute else self.interval(value, at)
            out.append(JointExpectation(joint.name, kind, parsed, _text(value), line))
        return out


def mentions_pi(text: str) -> bool:
    """Whether a number expression uses ``pi`` (a likely slip in a degree value)."""
    return re.search(r"\bpi\b", text) is not None


def _text(node) -> str:
    if isinstance(node, yaml.ScalarNode):
        return node.value
    if isinstance(node, yaml.SequenceNode):
        return "[" + ", ".join(_text(n) for n in node.value) + "]"
    return "{...}"


def kind(node) -> str:
    if isinstance(node, yaml.MappingNode):
        return "a mapping"
    if isinstance(node, yaml.SequenceNode):
        return "a list"
    tag = node.tag.rsplit(":", 1)[-1]
    if tag == "null":
        return "nothing"
    return {"str": "text", "int": "a number", "float": "a number", "bool": "true/false"}.get(
        tag, tag) + f" {node.value!r}" * (tag != "null")
