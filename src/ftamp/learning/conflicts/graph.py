"""The graph a conflict model reads: typed variable nodes and typed, ordered hyperedges of a
keyframe factored NLP (thesis ch. 9, "GNN with the Structure of a Factored-NLP" and "Encoding of
the Problem in the Initial Feature Vectors"). torch-free: the arrays are numpy, so datasets are
written and read without the learning extra.

Nodes: one per variable of the NLP (robot configurations ``R_k``, object poses ``X_k`` relative
to their parent at step k). Its initial feature vector z⁰ (:data:`LAYOUT`, :data:`FEATURE_DIM`
entries, unused slots zero — "padded") holds

* the variable class (robot configuration / object pose / other) and, for an object pose, the
  kind of its parent (initial placement, surface, robot, object) — no time index, no name;
* geometric parameters: an object's size and start pose (world x, y, z, yaw), a robot's base
  pose; the parent's geometry (a surface's centre and size, a robot's base, an object's size);
* the **unary constraints folded in** (they are not hyperedges): one flag per unary type
  (Ref, Pose, Grasp, self collision, static collision, Stability, other) and a Ref's value.

Hyperedges: one per constraint with two or more variables, its variables in the factor's own
order (``factor.keys``), typed by :func:`constraint_type`: the factor's ``ftype``, its variant
(Kin: pick / place / place_on / handover ...) and the ordered classes of its variables, e.g.
``Kin[pick](object_pose,robot_conf,object_pose)`` or ``Collision(robot_conf,object_pose)``. The
type selects the message network; two factors share one iff they are the same function of their
variables' classes.

Our NLP is PNTC's non-redundant form: an object's pose is stored once, relative to its parent,
and collisions read world poses through kinematic chains, so a collision of a held block with
another block is a 3-ary hyperedge (robot, held block, other block). The thesis' redundant form
adds an absolute pose per object and step with a PoseDiff constraint to its relative pose, so
that every collision is binary on absolute poses; here those chains are folded into the
hyperedge types instead (more types, the same information).
"""

from __future__ import annotations

import hashlib
import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from ftamp.nlp import FactoredNLP
from ftamp.nlp.variable import VarType

__all__ = ["LAYOUT", "FEATURE_DIM", "LAYOUT_SIGNATURE", "UNARY_TYPES", "TOKEN_DIM", "SCENE_DIM",
           "MAX_ROBOTS", "MAX_OBJECTS", "layout_hash", "pack_strings", "unpack_strings",
           "constraint_type", "encode_nlp", "plan_tokens", "scene_vector", "EncodedGraph"]

#: named slices of z⁰, in order: (name, width)
LAYOUT: tuple[tuple[str, int], ...] = (
    ("class", 3),          # robot_conf, object_pose, other
    ("parent_kind", 4),    # init, surface, robot, object (object poses only)
    ("size", 3),           # an object's box size
    ("pose", 4),           # an object's start pose / a robot's base pose: world x, y, z, yaw
    ("parent_geom", 5),    # surface: centre x, y, z, size x, y; robot: base x, y, z, yaw;
                           # object: size
    ("unary", 7),          # folded unary constraints (UNARY_TYPES)
    ("ref", 7),            # a Ref's value (robot: joints; object: x, y, z, yaw in its parent frame)
)
FEATURE_DIM = sum(w for _, w in LAYOUT)
_OFF = {}
_o = 0
for _n, _w in LAYOUT:
    _OFF[_n] = _o
    _o += _w
UNARY_TYPES = ("Ref", "Pose", "Grasp", "SelfCollision", "StaticCollision", "Stability", "other")
_CLASSES = (VarType.ROBOT_CONF, VarType.OBJECT_POSE)
_SHORT = {VarType.ROBOT_CONF: "robot_conf", VarType.OBJECT_POSE: "object_pose"}

#: one action token of the MLP-SEQ baseline: kind (pick, place, handover, other), the object's
#: size and start pose, the robot's base, the second robot's base (handover), the target's kind
#: (surface, object, start) and geometry
TOKEN_DIM = 4 + 3 + 4 + 4 + 4 + 3 + 5
MAX_ROBOTS = 3
MAX_OBJECTS = 7
#: scene parametrisation C of the MLP baselines: robot bases, object sizes + start poses (padded)
SCENE_DIM = 4 * MAX_ROBOTS + 7 * MAX_OBJECTS


def layout_hash() -> str:
    """A digest of the item layout (features, unary types, token and scene widths):
    ``tests/learning/conflicts`` pins it, so that a change of the layout without a new
    :data:`LAYOUT_SIGNATURE` fails there."""
    text = repr((LAYOUT, UNARY_TYPES, TOKEN_DIM, SCENE_DIM, "entity4", "time"))
    return hashlib.sha256(text.encode()).hexdigest()[:12]


#: the item layout's signature: the datasets' ``signature`` in the registry and every model
#: file's (a model file of another layout is refused, naming both)
LAYOUT_SIGNATURE = "gnn_conflicts/v1"


def pack_strings(strings: Sequence[str]) -> np.ndarray:
    """Names as one uint8 array (UTF-8, newline-separated): dataset items hold numeric arrays
    only."""
    return np.frombuffer("\n".join(strings).encode(), dtype=np.uint8).copy()


def unpack_strings(arr: np.ndarray) -> list[str]:
    """The names :func:`pack_strings` packed."""
    text = np.asarray(arr, dtype=np.uint8).tobytes().decode()
    return text.split("\n") if text else []


def _yaw(T: np.ndarray) -> float:
    return float(math.atan2(T[1, 0], T[0, 0]))


def _pose4(T: np.ndarray) -> np.ndarray:
    return np.array([T[0, 3], T[1, 3], T[2, 3], _yaw(T)])


def _base(world, robot: str) -> np.ndarray:
    b = world.robots[robot].model.base_pose
    T = np.eye(4)
    T[:3, :3], T[:3, 3] = b.rotation, b.translation
    return _pose4(T)


def _vclass(v) -> str:
    return _SHORT.get(v.vtype, "other")


def constraint_type(f, nlp: FactoredNLP) -> str:
    """The hyperedge type of factor ``f``: ``ftype[variant](class, class, ...)``."""
    variant = getattr(f, "variant", "")
    head = f"{f.ftype}[{variant}]" if variant else f.ftype
    return head + "(" + ",".join(_vclass(nlp.variable(k)) for k in f.keys) + ")"


def _unary_kind(f) -> str:
    if f.ftype == "Collision":
        lab = f.label()
        return "SelfCollision" if lab[1] == lab[2] else "StaticCollision"
    return f.ftype if f.ftype in UNARY_TYPES else "other"


def _parent_kind(world, parent: str | None) -> int | None:
    if parent is None:
        return None
    if parent.endswith("_init"):
        return 0
    if parent in world.surfaces:
        return 1
    if parent in world.robots:
        return 2
    if parent in world.objects:
        return 3
    return None


def _put(z: np.ndarray, name: str, vals) -> None:
    vals = np.asarray(vals, dtype=float).reshape(-1)
    width = dict(LAYOUT)[name]
    z[_OFF[name]:_OFF[name] + min(width, vals.size)] = vals[:width]


def _node_features(v, world) -> np.ndarray:
    z = np.zeros(FEATURE_DIM)
    c = _vclass(v)
    z[_OFF["class"] + (_CLASSES.index(v.vtype) if v.vtype in _CLASSES else 2)] = 1.0
    if c == "robot_conf" and v.entity in world.robots:
        _put(z, "pose", _base(world, v.entity))
    elif c == "object_pose" and v.entity in world.objects:
        obj = world.objects[v.entity]
        _put(z, "size", obj.size)
        _put(z, "pose", _pose4(obj.init_pose))
        parent = (v.meta or {}).get("parent")
        pk = _parent_kind(world, parent)
        if pk is not None:
            z[_OFF["parent_kind"] + pk] = 1.0
            if pk == 1:
                s = world.surfaces[parent]
                _put(z, "parent_geom", [s.pose[0, 3], s.pose[1, 3], s.pose[2, 3],
                                        s.shape.size[0], s.shape.size[1]])
            elif pk == 2:
                _put(z, "parent_geom", _base(world, parent))
            elif pk == 3:
                _put(z, "parent_geom", world.objects[parent].size)
    return z


def _entity_param(v, world) -> np.ndarray:
    """e_i of the MLP baselines: which entity a variable belongs to, as its start pose (an
    object) or base pose (a robot)."""
    if v.entity in world.robots:
        return _base(world, v.entity)
    if v.entity in world.objects:
        return _pose4(world.objects[v.entity].init_pose)
    return np.zeros(4)


@dataclass(frozen=True)
class EncodedGraph:
    """The arrays of one NLP's graph (see the module docstring); ``keys[i]`` is node i."""

    keys: tuple[str, ...]    #: (packed with :func:`pack_strings` in the arrays)
    x: np.ndarray            #: (N, FEATURE_DIM) z⁰
    time: np.ndarray         #: (N,) keyframe index (the MLP baselines only)
    entity: np.ndarray       #: (N, 4) e_i (the MLP baselines only)
    etypes: tuple[str, ...]  #: the hyperedge types used here
    edge_type: np.ndarray    #: (E,) index into etypes
    edge_ptr: np.ndarray     #: (E + 1,) hyperedge e's nodes: edge_nodes[edge_ptr[e]:edge_ptr[e+1]]
    edge_nodes: np.ndarray   #: node indices, each hyperedge in its factor's key order

    def arrays(self) -> dict[str, np.ndarray]:
        """The named arrays of a dataset item."""
        return {"keys": pack_strings(self.keys), "x": self.x.astype(np.float32),
                "time": self.time.astype(np.int64), "entity": self.entity.astype(np.float32),
                "etypes": pack_strings(self.etypes),
                "edge_type": self.edge_type.astype(np.int64),
                "edge_ptr": self.edge_ptr.astype(np.int64),
                "edge_nodes": self.edge_nodes.astype(np.int64)}


def encode_nlp(nlp: FactoredNLP, world) -> EncodedGraph:
    """The graph of ``nlp`` (a keyframe NLP of a problem in ``world``; cost factors skipped)."""
    keys = tuple(nlp.keys)
    index = {k: i for i, k in enumerate(keys)}
    x = np.stack([_node_features(nlp.variable(k), world) for k in keys]) if keys else \
        np.zeros((0, FEATURE_DIM))
    for f in nlp.factors:
        if f.kind.value == "cost" or len(f.keys) != 1:
            continue
        i = index[f.keys[0]]
        x[i, _OFF["unary"] + UNARY_TYPES.index(_unary_kind(f))] = 1.0
        if f.ftype == "Ref" and getattr(f, "idx", None) is None:
            val = np.asarray(f.value, dtype=float)
            if nlp.variable(f.keys[0]).vtype == VarType.OBJECT_POSE and val.size == 6:
                val = np.array([val[0], val[1], val[2], val[5]])   # x, y, z, rotation about z
            _put(x[i], "ref", val)
    etypes: list[str] = []
    tindex: dict[str, int] = {}
    etype, ptr, nodes = [], [0], []
    for f in nlp.factors:
        if f.kind.value == "cost" or len(f.keys) < 2:
            continue
        t = constraint_type(f, nlp)
        if t not in tindex:
            tindex[t] = len(etypes)
            etypes.append(t)
        etype.append(tindex[t])
        nodes.extend(index[k] for k in f.keys)
        ptr.append(len(nodes))
    time = np.array([nlp.variable(k).time if nlp.variable(k).time is not None else 0 for k in keys])
    ent = (np.stack([_entity_param(nlp.variable(k), world) for k in keys]) if keys
           else np.zeros((0, 4)))
    return EncodedGraph(keys, x, time, ent, tuple(etypes), np.array(etype, dtype=np.int64),
                        np.array(ptr, dtype=np.int64), np.array(nodes, dtype=np.int64))


def _target_geom(world, target: str) -> tuple[int, np.ndarray]:
    if target.endswith("_init"):
        return 2, np.zeros(5)
    if target in world.surfaces:
        s = world.surfaces[target]
        return 0, np.array([s.pose[0, 3], s.pose[1, 3], s.pose[2, 3], s.shape.size[0],
                            s.shape.size[1]])
    if target in world.objects:
        o = world.objects[target]
        return 1, np.concatenate([_pose4(o.init_pose), [o.size[2]]])
    if target in world.robots:
        return 1, np.concatenate([_base(world, target), [0.0]])
    return 2, np.zeros(5)


def plan_tokens(plan: Sequence[str], world) -> np.ndarray:
    """(L, TOKEN_DIM) tokens A of a plan (``kind X R target`` / ``handover X R1 R2``) for the
    MLP-SEQ baseline: every name replaced by its geometry, so that no vocabulary of names is
    learned."""
    out = np.zeros((len(plan), TOKEN_DIM))
    for i, a in enumerate(plan):
        parts = a.split()
        kind = {"pick": 0, "place": 1, "handover": 2}.get(parts[0], 3)
        t = out[i]
        t[kind] = 1.0
        if len(parts) > 1 and parts[1] in world.objects:
            o = world.objects[parts[1]]
            t[4:7] = o.size
            t[7:11] = _pose4(o.init_pose)
        if len(parts) > 2 and parts[2] in world.robots:
            t[11:15] = _base(world, parts[2])
        if len(parts) > 3:
            if kind == 2 and parts[3] in world.robots:
                t[15:19] = _base(world, parts[3])
            else:
                k, g = _target_geom(world, parts[3])
                t[19 + k] = 1.0
                t[22:27] = g
    return out


def scene_vector(world) -> np.ndarray:
    """(SCENE_DIM,) scene parametrisation C: robot bases, then objects' size + start pose, in
    name order, zero-padded to :data:`MAX_ROBOTS` / :data:`MAX_OBJECTS`."""
    c = np.zeros(SCENE_DIM)
    for i, r in enumerate(sorted(world.robots)[:MAX_ROBOTS]):
        c[4 * i:4 * i + 4] = _base(world, r)
    o0 = 4 * MAX_ROBOTS
    for i, x in enumerate(sorted(world.objects)[:MAX_OBJECTS]):
        o = world.objects[x]
        c[o0 + 7 * i:o0 + 7 * i + 7] = np.concatenate([o.size, _pose4(o.init_pose)])
    return c
