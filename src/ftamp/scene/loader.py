"""Reading problem files (YAML, or JSON with the same schema) into :class:`~ftamp.scene.problem.Problem`.

Every error is a :class:`ftamp.errors.ProblemFileError` with ``source`` (the file), ``field`` (a
dotted path such as ``objects[2].size``) and ``value`` (the offending value); the message ends
with ``(line N)`` when the position in a YAML file is known.

Problem file schema (format ``ftamp-problem/1``)
================================================

Units: metres and radians (``*_deg`` keys take degrees). Unknown keys are errors (with the
closest known key suggested). ``?`` marks optional keys, with the default after ``=``.

Top level::

    format?: ftamp-problem/1     # the only version so far
    name: <name>                 # [A-Za-z][A-Za-z0-9_]*, as for every entity name
    description?: <text> = ""
    robots: [<robot>, ...]       # at least one
    surfaces?: [<surface>, ...] = []
    obstacles?: [<obstacle>, ...] = []
    objects?: [<object>, ...] = []
    goal: <goal>                 # must not be empty
    actions?: <actions> = [pick, place]
    plan?: [<action>, ...]       # a fixed task plan, e.g. [pick B Q B_init, place B Q goal]
                                 # (or one string "a; b; c"); the default plan of ftamp sample,
                                 # ignored by the planners
    settings?: <settings>

Names are unique over robots, surfaces, obstacles and objects, case-insensitively (PDDL planners
lower-case them), must not end in ``_init`` and must not be ``free``/``full``.

``<pose>`` — either ``[x, y, z]`` (no rotation) or a mapping ``{xyz: [x, y, z], <rotation>?}``
where ``<rotation>`` is at most one of ``yaw: θ``, ``yaw_deg: θ°`` (about z), ``rpy: [r, p, y]``,
``rpy_deg: [r°, p°, y°]`` (``R = Rz(y) Ry(p) Rx(r)``) or ``quat: [w, x, y, z]`` (normalised).

``<robot>``::

    name: <name>
    kind?: panda | mobile_panda | urdf | two_ended = panda
    base?: <pose> = identity     # world pose of the base frame; for mobile_panda the initial
                                 # x, y, yaw of the planar base (z: base height); for
                                 # two_ended the world pose of the standing end's frame
    q_init?: [q1, ...]           # arm joints; 7 for the Panda kinds; default: the Panda home
                                 # [0, -0.5, 0, -2.0, 0, 1.6, 0.78]
    urdf?: <path>                # kind urdf only, required there; relative to the file's folder;
                                 # the file must exist
    gripper_frame?: <frame name> # default: the robot model's end effector
    base_limits?: [[xmin, xmax], [ymin, ymax]]   # mobile_panda only; default: unbounded
    ends?: [<frame>, <frame>]    # two_ended only: its two end frames, root side first;
                                 # default (no urdf): the built-in climber's [foot_a, foot_b]
    anchor_end?: <frame>         # two_ended only: the end standing at the start = ends[0]

``<surface>`` (a static box objects may be placed on) and ``<obstacle>`` (a static box, never a
support)::

    name: <name>
    size: [sx, sy, sz]           # full side lengths, > 0
    pose: <pose>                 # world pose of the box CENTRE (top face at z + sz/2 if upright)
    placeable?: true | false = true   # surfaces only
    color?: [r, g, b(, a)]       # in [0, 1], for viewers

``<object>`` (movable)::

    name: <name>
    kind: block | ball | stick
    size: ...                    # block: [sx, sy, sz]; ball: r or [r];
                                 # stick: [length, radius] (capsule along the object's local x)
                                 #        or [sx, sy, sz] (thin box)
    init_parent: <surface or block name>      # what it rests on initially
    init_pose?: {at: [x, y], yaw?|yaw_deg?} = {at: [0, 0]}
                                 # or a full <pose>; see "initial pose" below
    color?: [r, g, b(, a)]

Initial pose convention: ``init_pose`` is the pose of the object's centre frame RELATIVE TO THE
TOP-FACE CENTRE FRAME OF ``init_parent`` (origin at the centre of the parent's top face, axes of
the parent). The shorthand ``{at: [x, y], yaw: θ}`` is the object resting upright on that face:
``xyz = (x, y, h)`` with ``h`` the rest height (half the block/box height, the radius of a ball or
capsule stick). The full form ``{xyz: [x, y, z], rpy: ...}`` gives the relative pose explicitly.
Either way the object's centre (x, y) must lie over the parent's top face, and no two initial
objects may interpenetrate by more than 1 mm, nor an object and a surface or obstacle (touching is
fine: a block resting on a table or on another block). Before a solve, the initial state must
also keep ``collision_margin`` between bodies (``ftamp check``,
:mod:`ftamp.validate.initial_state`).

``<goal>`` (a partial assignment of the thesis' SAS+ variables)::

    parents?: {X: <value>, ...}  # parent_X = value. value: a placeable surface, a robot (held),
                                 # another block (stacked), X_init (X at its initial placement),
                                 # or, for a ball, a stick (pushed by it)
    robots?: {R: free | full}    # robot_R = value

``parent_X = table`` means "placed on table by an action": an object that starts on ``table`` has
``parent_X = X_init`` there. A goal that cannot be reached is not an error of the file (the
planner reports it); a goal naming unknown entities, a non-placeable surface or X itself is.

``<actions>`` — the allowed actions, either a list of names ``[pick, place, handover]`` or a
mapping ``name: {restrictions}`` (``name: {}`` or ``name: null`` for none). Names: ``pick``,
``place``, ``handover``, ``push``, ``move``. Restrictions (lists of names; omitted = all)::

    robots: [R, ...]             # every action: the robots that may execute it
                                 # (move: mobile_panda robots only)
    objects: [X, ...]            # pick/place/handover/push: the objects it may act on
    pairs: {R: [X, ...]}         # pick/place/handover/push: robot R may act only on these
    top_only: true|false = false # pick: only an object with nothing on it may be picked
                                 # (also the behaviour without stacks)
    stacks: true|false = false   # pick: a block may be picked with others stacked on it
                                 # (the stack moves with it); not with top_only
    targets: [S, ...]            # place: the placeable surfaces / blocks one may place on
    capacity: {S: n}             # place: at most n (>= 1) objects directly on S
    tools: [stick, ...]          # push: the sticks that may push

``<settings>``::

    collision_margin?: 0.01      # [m] >= 0, clearance between bodies that must not touch
    waypoints_per_phase?: 20     # trajectory waypoints of each phase, >= 1
    grasps?: {X: [top | two_finger | touch, ...]}
                                 # allowed grasp models per object; default by kind:
                                 # block [top, two_finger], stick [two_finger], ball [touch]
    placement?: stable | centre = stable
                                 # stable: the centre of mass of every stack over its support's
                                 # top face shrunk by stability_margin; centre: each object's
                                 # centre over its direct support (the thesis' model; the
                                 # built-in benchmarks declare it)
    stability_margin?: 0.005     # [m] >= 0, for placement: stable
    sampling_evaluations?: <int> # >= 1: solver evaluations per conditional sampling operation
                                 # of ftamp sample; default: the sampler's (600)
    sampling_init?: ambient | center  # where those operations start a new variable; default
                                 # ambient (uniform within finite bounds)

YAML notes: numbers like ``1e-3`` are read as floats (YAML 1.2 rule; PyYAML's 1.1 rule would make
them strings); duplicate keys are errors; ``yes``/``no``/``on``/``off`` are booleans, so quote such
names. Aliases: at most :data:`MAX_ALIASES`, none recursive, at most :data:`MAX_NODES` nodes once
expanded; files: at most :data:`MAX_FILE_BYTES`. Error messages never print the file's text.
"""

from __future__ import annotations

import json
import math
import os
import re
import reprlib
from collections.abc import Mapping
from typing import Any

import yaml

from ftamp.errors import InputError, ProblemFileError
from ftamp.scene.problem import (
    ACTION_FIELDS, ACTION_NAMES, ActionSpec, Goal, ObjectSpec, ObstacleSpec, Pose, Problem,
    RobotSpec, Settings, SurfaceSpec, _num, _vec, normalize_object_size, object_rest_height,
    suggest,
)

__all__ = ["FORMAT", "MAX_ALIASES", "MAX_FILE_BYTES", "MAX_NODES", "load_problem",
           "problem_from_dict", "problem_from_text"]

FORMAT = "ftamp-problem/1"

#: a problem file (or text) larger than this is refused before it is parsed [bytes]
MAX_FILE_BYTES = 16 * 2**20
#: YAML aliases (``*name``) one problem file may use
MAX_ALIASES = 1000
#: YAML nodes of the document with every alias expanded (a "billion laughs" file is refused
#: while it is still a small graph, before anything expands it)
MAX_NODES = 1_000_000

_TOP = ("format", "name", "description", "robots", "surfaces", "obstacles", "objects", "goal",
        "actions", "plan", "settings")
_ROBOT = ("name", "kind", "base", "q_init", "urdf", "gripper_frame", "base_limits", "ends",
          "anchor_end")
_SURFACE = ("name", "size", "pose", "placeable", "color")
_OBSTACLE = ("name", "size", "pose", "color")
_OBJECT = ("name", "kind", "size", "init_parent", "init_pose", "color")
_POSE = ("xyz", "yaw", "yaw_deg", "rpy", "rpy_deg", "quat")
_ROT = ("yaw", "yaw_deg", "rpy", "rpy_deg", "quat")
_GOAL = ("parents", "robots")
_SETTINGS = ("collision_margin", "waypoints_per_phase", "grasps", "placement", "stability_margin",
             "sampling_evaluations", "sampling_init")
_NO = object()


# ----------------------------------------------------------------------------------------------
# YAML with duplicate-key detection, YAML 1.2 floats and node positions
# ----------------------------------------------------------------------------------------------

class _LimitError(Exception):
    """A YAML document over one of the loader's limits (aliases, expanded size, recursion)."""


class _Loader(yaml.SafeLoader):
    """Safe loader that rejects duplicate keys, reads ``1e-3`` as a float and limits aliases:
    at most :data:`MAX_ALIASES` of them, no recursive one, and at most :data:`MAX_NODES` nodes
    once every alias is expanded (checked on the composed graph, which shares aliased nodes)."""

    def __init__(self, stream) -> None:
        super().__init__(stream)
        self._aliases = 0

    def compose_node(self, parent, index):
        if self.check_event(yaml.AliasEvent):
            self._aliases += 1
            if self._aliases > MAX_ALIASES:
                mark = self.peek_event().start_mark
                raise _LimitError(f"more than {MAX_ALIASES} YAML aliases (*name), at line "
                                  f"{mark.line + 1}")
        return super().compose_node(parent, index)

    def construct_mapping(self, node, deep=False):
        if isinstance(node, yaml.MappingNode):
            seen = {}
            for key_node, _ in node.value:
                if key_node.tag == "tag:yaml.org,2002:merge":
                    continue
                key = self.construct_object(key_node, deep=True)
                try:
                    hash(key)
                except TypeError:
                    raise yaml.constructor.ConstructorError(
                        "while constructing a mapping", node.start_mark,
                        "found an unhashable key", key_node.start_mark) from None
                if key in seen:
                    raise yaml.constructor.ConstructorError(
                        "while constructing a mapping", node.start_mark,
                        f"found duplicate key {key!r} (first at line {seen[key] + 1})",
                        key_node.start_mark)
                seen[key] = key_node.start_mark.line
        return super().construct_mapping(node, deep=deep)


_Loader.add_implicit_resolver(
    "tag:yaml.org,2002:float",
    re.compile(r"^[-+]?(?:[0-9][0-9_]*)(?:\.[0-9_]*)?[eE][-+]?[0-9]+$"),
    list("-+0123456789"))


def _expanded_size(root) -> int:
    """Nodes of the document with every alias expanded, counted on the shared graph (each
    node once); raises :class:`_LimitError` over :data:`MAX_NODES` or for a recursive alias."""
    memo: dict[int, int] = {}
    active: set[int] = set()

    def size(node) -> int:
        k = id(node)
        if k in memo:
            return memo[k]
        if k in active:
            raise _LimitError(f"a recursive YAML alias (an anchor used inside itself), at line "
                              f"{node.start_mark.line + 1}")
        active.add(k)
        n = 1
        if isinstance(node, yaml.MappingNode):
            n += sum(size(a) + size(b) for a, b in node.value)
        elif isinstance(node, yaml.SequenceNode):
            n += sum(size(c) for c in node.value)
        active.discard(k)
        if n > MAX_NODES:
            raise _LimitError(f"more than {MAX_NODES} YAML nodes once its aliases are expanded "
                              f"(an alias bomb?), at line {node.start_mark.line + 1}")
        memo[k] = n
        return n

    return size(root)


def _node_lines(node, prefix: str, out: dict[str, int], depth: int = 0,
                seen: set[int] | None = None) -> None:
    """Record the line of every key / item path; a node reached again through an alias is
    not walked again (its paths keep no line), and the schema is shallow: stop at depth 16."""
    seen = set() if seen is None else seen
    if depth > 16 or id(node) in seen:
        return
    seen.add(id(node))
    if isinstance(node, yaml.MappingNode):
        for k, v in node.value:
            key = k.value if isinstance(k, yaml.ScalarNode) else "?"
            p = f"{prefix}.{key}" if prefix else str(key)
            out.setdefault(p, k.start_mark.line + 1)
            _node_lines(v, p, out, depth + 1, seen)
    elif isinstance(node, yaml.SequenceNode):
        for i, v in enumerate(node.value):
            p = f"{prefix}[{i}]"
            out.setdefault(p, v.start_mark.line + 1)
            _node_lines(v, p, out, depth + 1, seen)


def _short(text: str, n: int = 200) -> str:
    """A parser's message, cut short (it may quote a piece of the file)."""
    text = str(text)
    return text if len(text) <= n else text[:n] + "…"


def _parse_yaml(text: str, source: str) -> tuple[Any, dict[str, int]]:
    loader = None
    try:
        loader = _Loader(text)
        node = loader.get_single_node()
        if node is not None:
            _expanded_size(node)
        data = loader.construct_document(node) if node is not None else None
    except _LimitError as e:
        raise ProblemFileError(f"refused: {e}", source=source) from None
    except yaml.reader.ReaderError as e:
        raise ProblemFileError(f"YAML syntax error at character {e.position}: "
                               f"unacceptable character #x{e.character:04x}" if isinstance(e.character, int)
                               else f"YAML syntax error: {e}", source=source) from None
    except yaml.MarkedYAMLError as e:
        mark = e.problem_mark or e.context_mark
        where = f" at line {mark.line + 1}, column {mark.column + 1}" if mark else ""
        problem = _short(e.problem or e.context or "invalid YAML")
        raise ProblemFileError(f"YAML syntax error{where}: {problem}", source=source) from None
    except yaml.YAMLError as e:  # no mark: the message alone (never the file's text)
        raise ProblemFileError(f"YAML error ({type(e).__name__})", source=source) from None
    except RecursionError:
        raise ProblemFileError("YAML nesting too deep", source=source) from None
    finally:
        if loader is not None:
            loader.dispose()
    lines: dict[str, int] = {}
    if node is not None:
        _node_lines(node, "", lines)
    return data, lines


def _parse_json(text: str, source: str) -> Any:
    def pairs(items):
        d = {}
        for k, v in items:
            if k in d:
                raise ProblemFileError(f"duplicate key {k!r} in a JSON object", source=source,
                                       field=None)
            d[k] = v
        return d

    try:
        return json.loads(text, object_pairs_hook=pairs)
    except json.JSONDecodeError as e:
        raise ProblemFileError(f"JSON syntax error at line {e.lineno}, column {e.colno}: {e.msg}",
                               source=source) from None
    except RecursionError:
        raise ProblemFileError("JSON nesting too deep", source=source) from None


# ----------------------------------------------------------------------------------------------
# public entry points
# ----------------------------------------------------------------------------------------------

def load_problem(path: str | os.PathLike) -> Problem:
    """Read a problem file (``.json`` as JSON, anything else as YAML)."""
    source = os.fspath(path)
    try:
        if os.path.isdir(source):
            raise ProblemFileError("is a folder, not a problem file", source=source)
        with open(source, "rb") as fh:
            raw = fh.read(MAX_FILE_BYTES + 1)
    except FileNotFoundError:
        raise ProblemFileError("problem file not found", source=source) from None
    except OSError as e:
        raise ProblemFileError(f"cannot read the problem file: {e.strerror or e}", source=source) from None
    if len(raw) > MAX_FILE_BYTES:
        raise ProblemFileError(f"refused: larger than {MAX_FILE_BYTES // 2**20} MiB (the limit "
                               f"of a problem file)", source=source)
    try:
        text = raw.decode("utf-8")
    except UnicodeDecodeError as e:
        raise ProblemFileError(f"not UTF-8 text (byte {e.start})", source=source) from None
    fmt = "json" if source.lower().endswith(".json") else "yaml"
    return problem_from_text(text, source=source, fmt=fmt,
                             base_dir=os.path.dirname(os.path.abspath(source)))


def problem_from_text(text: str, source: str = "<string>", fmt: str = "yaml",
                      base_dir: str | None = None) -> Problem:
    """Parse problem-file text (``fmt`` 'yaml' or 'json'); relative URDF paths are resolved
    against ``base_dir`` (default: the current directory)."""
    if fmt not in ("yaml", "json"):
        raise ProblemFileError("unknown format, one of ['yaml', 'json']", source=source,
                               field="fmt", value=fmt)
    if not isinstance(text, str):
        raise ProblemFileError("problem text must be a str", source=source, value=type(text).__name__)
    if len(text) > MAX_FILE_BYTES:
        raise ProblemFileError(f"refused: larger than {MAX_FILE_BYTES // 2**20} MiB (the limit "
                               f"of a problem file)", source=source)
    if fmt == "json":
        data, lines = _parse_json(text, source), {}
    else:
        data, lines = _parse_yaml(text, source)
    return _Parser(source, base_dir, lines).problem(data)


def problem_from_dict(d: Mapping, source: str | None = None, base_dir: str | None = None) -> Problem:
    """Build a problem from a dict in the file schema (e.g. :meth:`Problem.to_dict`)."""
    return _Parser(source, base_dir, {}).problem(d)


# ----------------------------------------------------------------------------------------------
# the schema walker
# ----------------------------------------------------------------------------------------------

_SPLIT = re.compile(r"\.|(?=\[)")


def _join(prefix: str, field: str | None) -> str | None:
    if not field:
        return prefix or None
    if not prefix:
        return field
    return prefix + field if field.startswith("[") else f"{prefix}.{field}"


class _Elided(str):
    """A value too long to print whole, shown shortened (its repr is the text itself)."""

    def __repr__(self) -> str:
        return str(self)


_REPR = reprlib.Repr()
_REPR.maxstring, _REPR.maxother, _REPR.maxlevel = 80, 80, 3
_REPR.maxlist = _REPR.maxtuple = _REPR.maxdict = _REPR.maxset = 8


def _brief(value: Any) -> Any:
    """``value`` itself, or for a long string / a big list or mapping an :class:`_Elided`
    summary: an error names the value without printing a whole file's worth of it."""
    if isinstance(value, str):
        if len(value) <= 200:
            return value
        return _Elided(f"{value[:60]!r}… ({len(value)} characters)")
    if isinstance(value, (list, tuple, dict, Mapping)):
        r = _REPR.repr(value)
        if "..." in r:
            return _Elided(f"{r} ({type(value).__name__} of {len(value)} items)")
    return value


class _Parser:
    def __init__(self, source: str | None, base_dir: str | None, lines: dict[str, int]):
        self.source = source
        self.base_dir = base_dir
        self.lines = lines

    # errors ---------------------------------------------------------------------------------
    def _line(self, field: str | None) -> str:
        if not field or not self.lines:
            return ""
        parts = _SPLIT.split(field)
        while parts:
            p = ".".join(parts).replace(".[", "[")
            if p in self.lines:
                return f" (line {self.lines[p]})"
            parts.pop()
        return ""

    def err(self, message: str, field: str | None, value: Any = _NO) -> ProblemFileError:
        has = value is not _NO
        return ProblemFileError(message + self._line(field), source=self.source, field=field,
                                value=_brief(value) if has else None, has_value=has)

    def build(self, prefix: str, fn, *args, **kw):
        """Call a validating constructor; re-raise its error with the file and the full path."""
        try:
            return fn(*args, **kw)
        except InputError as e:
            reason = getattr(e, "reason", None) or str(e)
            has = getattr(e, "has_value", e.value is not None)
            field = _join(prefix, e.field)
            raise self.err(reason, field, e.value if has else _NO) from None

    # type helpers ---------------------------------------------------------------------------
    def mapping(self, v: Any, path: str, known: tuple[str, ...], required: tuple[str, ...] = ()) -> Mapping:
        if not isinstance(v, Mapping):
            raise self.err(f"must be a mapping with keys {list(known)}", path or None, v)
        for k in v:
            if not isinstance(k, str):
                raise self.err(f"keys must be strings, one of {list(known)}", path or None, k)
            if k not in known:
                raise self.err(f"unknown field{suggest(k, known)}; known fields: {list(known)}",
                               _join(path, k), k)
        for k in required:
            if k not in v:
                raise self.err(f"missing required field '{k}'", _join(path, k))
        return v

    def seq(self, v: Any, path: str) -> list:
        if not isinstance(v, list):
            raise self.err("must be a list", path, v)
        return v

    def string(self, v: Any, path: str) -> str:
        if not isinstance(v, str):
            hint = " (quote it: yes/no/on/off are booleans in YAML)" if isinstance(v, bool) else ""
            raise self.err(f"must be a string{hint}", path, v)
        return v

    # sections ---------------------------------------------------------------------------------
    def problem(self, d: Any) -> Problem:
        if d is None:
            raise self.err("the problem file is empty", None)
        if not isinstance(d, Mapping):
            raise self.err(f"the top level must be a mapping with keys {list(_TOP)} (it is a "
                           f"{type(d).__name__})", None)
        d = self.mapping(d, "", _TOP, required=("name", "robots", "goal"))
        if "format" in d and d["format"] != FORMAT:
            raise self.err(f"unsupported format, expected '{FORMAT}'", "format", d["format"])
        name = self.string(d["name"], "name")
        description = d.get("description", "")
        if description is None:
            description = ""
        description = self.string(description, "description")
        robots = [self.robot(r, f"robots[{i}]") for i, r in enumerate(self.seq(d["robots"], "robots"))]
        surfaces = [self.box(s, f"surfaces[{i}]", SurfaceSpec)
                    for i, s in enumerate(self.seq(d.get("surfaces") or [], "surfaces"))]
        obstacles = [self.box(s, f"obstacles[{i}]", ObstacleSpec)
                     for i, s in enumerate(self.seq(d.get("obstacles") or [], "obstacles"))]
        objects = [self.object(o, f"objects[{i}]")
                   for i, o in enumerate(self.seq(d.get("objects") or [], "objects"))]
        goal = self.goal(d["goal"])
        actions = self.actions(d["actions"]) if "actions" in d else None
        settings = self.settings(d.get("settings"))
        kw = {} if actions is None else {"actions": actions}
        if d.get("plan") is not None:
            kw["plan"] = self.plan(d["plan"])
        return self.build("", Problem, name=name, description=description, robots=robots,
                          surfaces=surfaces, obstacles=obstacles, objects=objects, goal=goal,
                          settings=settings, source=self.source, **kw)

    def pose(self, v: Any, path: str, rest_height: float | None = None) -> Pose:
        if isinstance(v, list):
            return self.build(path, lambda: Pose(_vec(v, 3, "xyz")))
        known = _POSE + (("at",) if rest_height is not None else ())
        m = self.mapping(v, path, known)
        rot = [k for k in _ROT if k in m]
        if len(rot) > 1:
            raise self.err(f"give at most one rotation, got {rot}", _join(path, rot[1]), m[rot[1]])
        if "at" in m:
            if "xyz" in m:
                raise self.err("give either 'at' (resting) or 'xyz' (full pose), not both",
                               _join(path, "at"), m["at"])
            if rot and rot[0] not in ("yaw", "yaw_deg"):
                raise self.err("'at' (resting upright) only takes 'yaw' or 'yaw_deg'",
                               _join(path, rot[0]), m[rot[0]])
            at = self.build(path, _vec, m["at"], 2, "at")
            xyz = (at[0], at[1], rest_height)
        elif "xyz" in m:
            xyz = self.build(path, _vec, m["xyz"], 3, "xyz")
        else:
            need = "'xyz' (or 'at')" if rest_height is not None else "'xyz'"
            raise self.err(f"missing required field {need}", _join(path, "xyz"))
        if not rot:
            return self.build(path, Pose, xyz)
        k = rot[0]
        val = m[k]
        if k == "yaw":
            return self.build(path, Pose.from_yaw, xyz, self.build(path, _num, val, "yaw"))
        if k == "yaw_deg":
            return self.build(path, Pose.from_yaw, xyz, math.radians(self.build(path, _num, val, "yaw_deg")))
        if k == "rpy":
            return self.build(path, Pose.from_rpy, xyz, self.build(path, _vec, val, 3, "rpy"))
        if k == "rpy_deg":
            rpy = self.build(path, _vec, val, 3, "rpy_deg")
            return self.build(path, Pose.from_rpy, xyz, tuple(math.radians(a) for a in rpy))
        return self.build(path, Pose, xyz, self.build(path, _vec, val, 4, "quat"))

    def robot(self, v: Any, path: str) -> RobotSpec:
        m = self.mapping(v, path, _ROBOT, required=("name",))
        kw = {k: m[k] for k in ("name", "kind", "q_init", "gripper_frame", "base_limits", "ends",
                                "anchor_end") if k in m}
        if "base" in m:
            kw["base"] = self.pose(m["base"], f"{path}.base")
        if "urdf" in m:
            urdf = m["urdf"]
            if isinstance(urdf, str) and urdf and not os.path.isabs(os.path.expanduser(urdf)) and self.base_dir:
                urdf = os.path.join(self.base_dir, urdf)
            kw["urdf"] = urdf
        return self.build(path, RobotSpec, **kw)

    def box(self, v: Any, path: str, cls):
        m = self.mapping(v, path, _SURFACE if cls is SurfaceSpec else _OBSTACLE,
                         required=("name", "size", "pose"))
        kw = {k: m[k] for k in m if k != "pose"}
        kw["pose"] = self.pose(m["pose"], f"{path}.pose")
        return self.build(path, cls, **kw)

    def object(self, v: Any, path: str) -> ObjectSpec:
        m = self.mapping(v, path, _OBJECT, required=("name", "kind", "size", "init_parent"))
        size = self.build(path, normalize_object_size, m["kind"], m["size"])
        h = object_rest_height(m["kind"], size)
        pose = self.pose(m.get("init_pose", {"at": [0.0, 0.0]}), f"{path}.init_pose", rest_height=h)
        return self.build(path, ObjectSpec, name=m["name"], kind=m["kind"], size=size,
                          init_parent=m["init_parent"], init_pose=pose, color=m.get("color"))

    def goal(self, v: Any) -> Goal:
        m = self.mapping(v, "goal", _GOAL)
        kw = {}
        for k in _GOAL:
            if k in m:
                self.mapping(m[k], f"goal.{k}", tuple(str(x) for x in m[k]) if isinstance(m[k], Mapping) else ())
                kw[k] = m[k]
        return self.build("goal", Goal, **kw)

    def actions(self, v: Any) -> list[ActionSpec]:
        out = []
        if isinstance(v, list):
            for i, a in enumerate(v):
                if not isinstance(a, str) or a not in ACTION_NAMES:
                    raise self.err(f"unknown action{suggest(a, ACTION_NAMES)}; one of {list(ACTION_NAMES)}",
                                   f"actions[{i}]", a)
                out.append(ActionSpec(a))
            return out
        m = self.mapping(v, "actions", ACTION_NAMES)
        for name, r in m.items():
            p = f"actions.{name}"
            r = {} if r is None else self.mapping(r, p, ACTION_FIELDS[name])
            out.append(self.build(p, ActionSpec, name, **r))
        return out

    def plan(self, v: Any) -> list[str]:
        """``plan``: a list of actions, or one string of actions separated by ';'."""
        if isinstance(v, str):
            steps = [a.strip() for a in v.split(";") if a.strip()]
        else:
            steps = [self.string(a, f"plan[{i}]") for i, a in enumerate(self.seq(v, "plan"))]
        if not steps:
            raise self.err("a fixed plan needs at least one action (omit the key for none)",
                           "plan", v)
        return steps

    def settings(self, v: Any) -> Settings:
        if v is None:
            return Settings()
        m = self.mapping(v, "settings", _SETTINGS)
        return self.build("settings", Settings, **m)
