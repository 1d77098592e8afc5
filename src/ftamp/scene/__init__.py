"""TAMP problem model and its file format (YAML / JSON).

* :mod:`ftamp.scene.problem` — the frozen, validated dataclasses (:class:`Problem`, ...) and
  :func:`problem_to_dict`, a problem as a plain dict of the file schema.
* :mod:`ftamp.scene.loader` — :func:`load_problem`, :func:`problem_from_dict`,
  :func:`problem_from_text`; its docstring is the reference of the file schema.
* :mod:`ftamp.scene.writer` — :func:`dump_problem` (round-trips with the loader).
"""

from ftamp.scene.loader import FORMAT, load_problem, problem_from_dict, problem_from_text
from ftamp.scene.problem import (
    ACTION_FIELDS, ACTION_NAMES, DEFAULT_ACTIONS, DEFAULT_GRASPS, GRASP_MODELS, OBJECT_KINDS,
    PANDA_HOME_Q, ROBOT_KINDS, TOUCH_TOLERANCE, ActionSpec, Entity, Goal, ObjectSpec, ObstacleSpec,
    Pose, Problem, RobotSpec, Settings, SurfaceSpec, problem_to_dict,
)
from ftamp.scene.writer import dump_problem, dumps_problem

__all__ = [
    "ACTION_FIELDS", "ACTION_NAMES", "DEFAULT_ACTIONS", "DEFAULT_GRASPS", "FORMAT", "GRASP_MODELS",
    "OBJECT_KINDS", "PANDA_HOME_Q", "ROBOT_KINDS", "TOUCH_TOLERANCE", "ActionSpec", "Entity",
    "Goal", "ObjectSpec", "ObstacleSpec", "Pose", "Problem", "RobotSpec", "Settings",
    "SurfaceSpec", "dump_problem", "dumps_problem", "load_problem", "problem_from_dict",
    "problem_from_text", "problem_to_dict",
]
