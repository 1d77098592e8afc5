"""Fuzzing the loader: random mutations of valid files only ever raise ProblemFileError."""

from __future__ import annotations

import json
from pathlib import Path

import yaml
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from ftamp.errors import ProblemFileError
from ftamp.scene import Problem, problem_from_dict, problem_from_text

PROBLEMS = Path(__file__).resolve().parents[2] / "src" / "ftamp" / "benchmarks" / "problems"
TEXTS = [p.read_text() for p in sorted(PROBLEMS.glob("*.yaml"))]
DICTS = [yaml.safe_load(t) for t in TEXTS]

KEYS = ["name", "kind", "size", "pose", "xyz", "at", "yaw", "quat", "rpy", "init_parent", "goal",
        "parents", "robots", "objects", "surfaces", "actions", "pick", "settings", "A", "B", "Q",
        "table", "urdf", "base_limits", "capacity", "pairs", "top_only", "grasps"]

scalars = st.one_of(
    st.none(), st.booleans(), st.integers(-10**20, 10**20), st.just(10**400),
    st.floats(allow_nan=True, allow_infinity=True), st.text(max_size=8),
    st.sampled_from(["A", "B", "Q", "W", "table", "A_init", "free", "panda", "block", "ball",
                     "stick", "urdf", "mobile_panda", "pick", "top"]),
)
values = st.recursive(scalars, lambda c: st.one_of(st.lists(c, max_size=4),
                                                   st.dictionaries(st.sampled_from(KEYS) | st.text(max_size=4),
                                                                   c, max_size=3)),
                      max_leaves=8)


def _containers(obj, out):
    out.append(obj)
    children = obj.values() if isinstance(obj, dict) else obj if isinstance(obj, list) else ()
    for c in children:
        if isinstance(c, (dict, list)):
            _containers(c, out)
    return out


def _check(fn):
    try:
        result = fn()
    except ProblemFileError:
        return
    assert isinstance(result, Problem)


@settings(derandomize=True, max_examples=400, deadline=None,
          suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large])
@given(data=st.data())
def test_dict_mutations_raise_only_problem_file_error(data):
    d = json.loads(json.dumps(data.draw(st.sampled_from(DICTS))))
    for _ in range(data.draw(st.integers(1, 3))):
        conts = [c for c in _containers(d, []) if c]
        if not conts:
            break
        c = data.draw(st.sampled_from(conts))
        op = data.draw(st.sampled_from(["delete", "rename", "replace", "duplicate", "add"]))
        if isinstance(c, dict):
            k = data.draw(st.sampled_from(sorted(c)))
            if op == "delete":
                del c[k]
            elif op == "rename":
                c[data.draw(st.sampled_from(KEYS) | st.text(max_size=6))] = c.pop(k)
            elif op == "add":
                c[data.draw(st.sampled_from(KEYS))] = data.draw(values)
            else:
                c[k] = data.draw(values)
        else:
            i = data.draw(st.integers(0, len(c) - 1))
            if op == "delete":
                del c[i]
            elif op == "duplicate":
                c.append(json.loads(json.dumps(c[i])))
            elif op == "add":
                c.append(data.draw(values))
            else:
                c[i] = data.draw(values)
    _check(lambda: problem_from_dict(d, source="fuzz.yaml"))
    # and through the YAML text (when PyYAML can represent what we built)
    _check(lambda: problem_from_text(yaml.safe_dump(d), source="fuzz.yaml"))


@settings(derandomize=True, max_examples=300, deadline=None,
          suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large])
@given(data=st.data())
def test_text_mutations_raise_only_problem_file_error(data):
    text = data.draw(st.sampled_from(TEXTS))
    op = data.draw(st.sampled_from(["truncate", "insert", "delete", "replace"]))
    i = data.draw(st.integers(0, len(text)))
    if op == "truncate":
        text = text[:i]
    elif op == "insert":
        text = text[:i] + data.draw(st.text(min_size=1, max_size=5)) + text[i:]
    elif op == "delete":
        text = text[:i] + text[i + data.draw(st.integers(1, 40)):]
    else:
        text = text[:i] + data.draw(st.sampled_from(["{", "]", ":", "- ", "\t", "&a", "*a", "!!binary ",
                                                     "1e999", ".nan", "'", "\x00", "<<: "])) + text[i + 1:]
    fmt = data.draw(st.sampled_from(["yaml", "json"]))
    _check(lambda: problem_from_text(text, source="fuzz.txt", fmt=fmt))


ADVERSARIAL = [
    "name: a\nrobots: [{name: R}]\ngoal: {robots: {R: free}}\nsurfaces: [{name: t, size: &x [*x], pose: [0, 0, 0]}]\n",
    "name: a\nrobots: [{name: R, base: [1" + "0" * 400 + ", 0, 0]}]\ngoal: {robots: {R: free}}\n",
    "name: a\nrobots: [{name: R, q_init: !!binary aGVsbG8=}]\ngoal: {robots: {R: free}}\n",
    "name: a\nrobots: [{name: R}]\ngoal: {robots: {R: free}}\n? [1, 2]\n: 3\n",
    "name: a\nrobots: [{name: R}]\ngoal: {robots: {R: free}}\n1: 2\n",
    "name: 2020-01-01\nrobots: [{name: R}]\ngoal: {robots: {R: free}}\n",
    "!!python/object:os.system {}\n",
    "name: a\nrobots: !!set {R: null}\ngoal: {robots: {R: free}}\n",
    "base: &b {name: R}\nname: a\nrobots: [{<<: *b, kind: panda}]\ngoal: {robots: {R: free}}\n",
    "[" * 5000,
]


def test_adversarial_texts():
    for text in ADVERSARIAL:
        _check(lambda: problem_from_text(text, source="adv.yaml"))
