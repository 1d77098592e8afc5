"""A trained DGCS model as the keyframe solver's warm start (thesis ch. 8, "the planner can
load a model as a warm start"; option ``warm_start=MODEL`` of every solver).

The solvers reach this module by name (:func:`ftamp.solvers.warm_start.load_warm_start`
imports it only when a model is asked for), so a run without the option never imports torch.

:meth:`DGCSWarmStart.bind` draws the problem-instance image τ of a problem
(:func:`~ftamp.learning.dgcs.scenes.tau_of_world`: its goal objects, goal surfaces and
everything else as obstacles); :meth:`BoundDGCS.starts` then answers, for any factored NLP a
solver is about to solve, either ``None`` — the NLP is not the model's graph, and the solver
starts at random as without the option — or ``n`` initial guesses drawn from the generator. An
NLP matches when its compaction (:func:`ftamp.nlp.compact`, what the solver solves) has the
model scenario's variables in its order and the scenario's assignment-structure signature
(:meth:`~ftamp.learning.dgcs.generators.Scenario.graph_signature`: variable kinds and sizes,
factor types, scopes and rows), in a problem whose robots are the scenario's — the same names,
joint counts and base poses (:func:`~ftamp.learning.dgcs.generators.robot_layout`): the model's
configurations are joint angles of arms standing there, and τ's camera looks at the
scenario's table. The solver projects every guess, and what it returns is checked as always.
"""

from __future__ import annotations

import logging
from pathlib import Path

import numpy as np
import torch

from ftamp.errors import InputError
from ftamp.learning.dgcs.generators import robot_layout, same_layout, scenario_of
from ftamp.learning.dgcs.scenes import tau_of_world
from ftamp.learning.dgcs.train import MODEL_NAMES, load_net
from ftamp.learning.modelfile import read_manifest
from ftamp.nlp.compact import compact
from ftamp.sampling.structure import AssignmentStructure

__all__ = ["DGCSWarmStart", "BoundDGCS"]

logger = logging.getLogger(__name__)


class DGCSWarmStart:
    """A DGCS generator (any of :data:`~ftamp.learning.dgcs.train.MODEL_NAMES`) and the graph
    it was trained for."""

    def __init__(self, net, scenario, source: str = ""):
        self.net = net
        self.scenario = scenario
        self.source = source
        self.graph_signature = scenario.graph_signature()
        self.layout = scenario.robot_layout()

    @classmethod
    def from_file(cls, path: str | Path) -> "DGCSWarmStart":
        """A model file of ``ftamp train``; its manifest is read first, so a file of another
        kind is an :class:`~ftamp.errors.InputError` naming the file and the field."""
        p = Path(path)
        man = read_manifest(p)
        if man.get("model") not in MODEL_NAMES:
            raise InputError(f"not a DGCS model (model {man.get('model')!r}; a warm start needs "
                             f"one of {', '.join(MODEL_NAMES)})", source=str(p), field="model",
                             value=man.get("model"), has_value=True)
        scenario = scenario_of(signature=man.get("signature"))
        net, _ = load_net(p)
        return cls(net, scenario, str(p))

    def bind(self, domain) -> "BoundDGCS | None":
        """The warm start for one problem (a :class:`~ftamp.pntc.Domain`), or ``None`` — then
        nothing matches — when its robots are not the scenario's (names, joints, bases within
        0.1 mm) or its τ cannot be drawn."""
        if not same_layout(robot_layout(domain.world), self.layout):
            logger.info("warm start %s: the robots are not where the model's scenario puts "
                        "them; random starts", self.source)
            return None
        tau = tau_of_world(domain.world, dict(domain.goal))
        if tau is None:
            logger.info("warm start %s: this problem has no table-scene picture; random starts",
                        self.source)
            return None
        return BoundDGCS(self, torch.tensor(tau[None], dtype=torch.float32))


class BoundDGCS:
    """A :class:`DGCSWarmStart` with the image τ of one problem."""

    def __init__(self, model: DGCSWarmStart, tau: torch.Tensor):
        self.model = model
        self.tau = tau
        keys = model.scenario.keys
        self._keys = tuple(keys)
        self._needed = frozenset(keys)

    def matches(self, nlp) -> bool:
        """Whether ``nlp``'s compaction is the model's graph."""
        if not self._needed <= set(nlp.keys):      # cheap: most NLPs of a run are subgraphs
            return False
        c = compact(nlp).nlp
        if tuple(c.keys) != self._keys:
            return False
        return AssignmentStructure.from_nlp(c).signature() == self.model.graph_signature

    def starts(self, nlp, n: int, seed: int, time_limit: float | None = None,
               init=None) -> list[dict[str, np.ndarray]] | None:
        """``n`` initial guesses (key → value, the compacted NLP's keys) for ``nlp`` drawn with
        ``seed``, or ``None`` when ``nlp`` is not the model's graph. A given ``init`` (a partial
        solution, e.g. the graph database's) overrides the guesses on its variables.
        ``time_limit``: unused (one batch of the network takes milliseconds)."""
        if n < 1 or not self.matches(nlp):
            return None
        g = torch.Generator().manual_seed(int(seed))
        with torch.no_grad():
            x = self.model.net.sample(self.tau, n, generator=g)[0].double().numpy()
        guesses = [self.model.scenario.unflatten(row) for row in x]
        return guesses if init is None else [{**guess, **init} for guess in guesses]
