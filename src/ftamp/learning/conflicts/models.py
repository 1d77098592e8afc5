"""The conflict classifiers (thesis ch. 9) in torch: the GNN over the factored NLP and the two
baselines of its accuracy table, MLP and MLP-SEQ. Each returns one logit per variable node of
P(the variable lies in a minimal infeasible subgraph); the thesis' feasibility score is
ŷ = 1 − sigmoid(logit).

* :class:`ConflictGNN` — z⁰ encoded to ``hidden``; K rounds of message passing with their own
  weights: per hyperedge type a message MLP over the **ordered concatenation** of its variables'
  states, returning one message per argument; element-wise **max** over the messages a variable
  receives (torch-geometric's :class:`~torch_geometric.nn.aggr.MaxAggregation`); one update MLP
  shared by every variable (residual); then a classifier MLP. torch-geometric's ``HeteroConv``
  convolves typed *pairwise* edges, one source and one target, whereas a factor's message
  depends on all its arguments jointly and in order, so the hyperedge messages are computed per
  type here and only the aggregation is PyG's.
* :class:`ConflictMLP` — ``MLP(z̃⁰ᵢ, A, C)``: the variable's z⁰ with its time index and entity
  parameter, the whole plan's action tokens A (padded to ``max_len``) and the scene C.
* :class:`ConflictMLPSeq` — ``MLP(z̃⁰ᵢ, GRU(A), C)``: the plan encoded by a GRU.

:func:`collate` batches dataset items (their numpy arrays) into one :class:`Batch`.
"""

from __future__ import annotations

import contextlib
from collections.abc import Iterator, Mapping, Sequence
from dataclasses import dataclass

import numpy as np
import torch
from torch import nn
from torch_geometric.nn.aggr import MaxAggregation

from ftamp.learning.conflicts.graph import FEATURE_DIM, SCENE_DIM, TOKEN_DIM, unpack_strings

__all__ = ["Batch", "collate", "torch_threads", "ConflictGNN", "ConflictMLP", "ConflictMLPSeq",
           "MODEL_CLASSES", "build_model"]


@contextlib.contextmanager
def torch_threads(n: int = 1) -> Iterator[None]:
    """torch's intra-op threads set to ``n`` inside the block (restored after): these graphs
    are small (tens to thousands of nodes), where thread start-up costs more than it gains —
    63 s instead of 6 s for the tests' GNN on the 2-core VM with torch's default threads."""
    old = torch.get_num_threads()
    torch.set_num_threads(n)
    try:
        yield
    finally:
        torch.set_num_threads(old)


@dataclass
class Batch:
    """Several graphs as one: nodes concatenated, hyperedges grouped by vocabulary type."""

    x: torch.Tensor                      #: (N, FEATURE_DIM)
    groups: dict[int, torch.Tensor]      #: type index -> (E_t, arity_t) node indices
    node_graph: torch.Tensor             #: (N,) which graph a node belongs to
    time: torch.Tensor                   #: (N,)
    entity: torch.Tensor                 #: (N, 4)
    tokens: torch.Tensor                 #: (B, L, TOKEN_DIM), zero-padded
    lengths: torch.Tensor                #: (B,) plan lengths
    scene: torch.Tensor                  #: (B, SCENE_DIM)
    y: torch.Tensor | None               #: (N,) labels (1: in a conflict) when the items have them
    unknown_types: int                   #: hyperedges whose type is not in the vocabulary (dropped)


def collate(items: Sequence[Mapping[str, np.ndarray]], vocab: Mapping[str, int]) -> Batch:
    """One :class:`Batch` of ``items`` (dataset items or :func:`~.graph.encode_nlp` arrays with
    ``tokens``/``scene``); hyperedge types are looked up in ``vocab`` (type name -> index)."""
    xs, times, ents, graph_of, ys = [], [], [], [], []
    groups: dict[int, list[np.ndarray]] = {}
    unknown = 0
    off = 0
    max_len = max([len(it["tokens"]) for it in items] + [1])
    tokens = np.zeros((len(items), max_len, TOKEN_DIM), dtype=np.float32)
    lengths = np.zeros(len(items), dtype=np.int64)
    scene = np.zeros((len(items), SCENE_DIM), dtype=np.float32)
    for b, it in enumerate(items):
        n = len(it["x"])
        xs.append(np.asarray(it["x"], dtype=np.float32))
        times.append(np.asarray(it["time"]))
        ents.append(np.asarray(it["entity"], dtype=np.float32))
        graph_of.append(np.full(n, b))
        if "y" in it:
            ys.append(np.asarray(it["y"], dtype=np.float32))
        names = unpack_strings(it["etypes"])
        ptr, nodes = it["edge_ptr"], it["edge_nodes"]
        for e, t in enumerate(it["edge_type"]):
            v = vocab.get(names[int(t)])
            if v is None:
                unknown += 1
                continue
            groups.setdefault(v, []).append(nodes[ptr[e]:ptr[e + 1]] + off)
        L = len(it["tokens"])
        tokens[b, :L] = it["tokens"]
        lengths[b] = L
        scene[b] = it["scene"]
        off += n
    return Batch(
        x=torch.from_numpy(np.concatenate(xs)),
        groups={t: torch.from_numpy(np.stack(g).astype(np.int64)) for t, g in groups.items()},
        node_graph=torch.from_numpy(np.concatenate(graph_of).astype(np.int64)),
        time=torch.from_numpy(np.concatenate(times).astype(np.float32)),
        entity=torch.from_numpy(np.concatenate(ents)),
        tokens=torch.from_numpy(tokens), lengths=torch.from_numpy(lengths),
        scene=torch.from_numpy(scene),
        y=torch.from_numpy(np.concatenate(ys)) if len(ys) == len(items) else None,
        unknown_types=unknown)


def _mlp(n_in: int, n_hidden: int, n_out: int) -> nn.Sequential:
    return nn.Sequential(nn.Linear(n_in, n_hidden), nn.ReLU(), nn.Linear(n_hidden, n_out))


class ConflictGNN(nn.Module):
    """The thesis' GNN (see the module docstring). ``types``: (name, arity) per vocabulary
    index."""

    def __init__(self, types: Sequence[tuple[str, int]], hidden: int = 32, message: int = 32,
                 iterations: int = 3):
        super().__init__()
        self.types = [(str(n), int(a)) for n, a in types]
        self.hidden, self.message, self.iterations = hidden, message, iterations
        self.encode = _mlp(FEATURE_DIM, hidden, hidden)
        self.messages = nn.ModuleList(
            nn.ModuleDict({str(t): _mlp(a * hidden, hidden, a * message)
                           for t, (_, a) in enumerate(self.types)})
            for _ in range(iterations))
        self.updates = nn.ModuleList(_mlp(hidden + message, hidden, hidden)
                                     for _ in range(iterations))
        self.aggregate = MaxAggregation()
        self.classify = _mlp(hidden, hidden, 1)

    def forward(self, batch: Batch) -> torch.Tensor:
        z = self.encode(batch.x)
        n = z.shape[0]
        for k in range(self.iterations):
            msgs, targets = [], []
            for t, nodes in batch.groups.items():
                e, a = nodes.shape
                h = z[nodes].reshape(e, a * self.hidden)          # ordered concatenation
                msgs.append(self.messages[k][str(t)](h).reshape(e * a, self.message))
                targets.append(nodes.reshape(-1))
            if msgs:
                agg = self.aggregate(torch.cat(msgs), torch.cat(targets), dim_size=n)
            else:
                agg = z.new_zeros((n, self.message))
            z = z + self.updates[k](torch.cat([agg, z], dim=1))
        return self.classify(z).squeeze(-1)


def _node_input(batch: Batch) -> torch.Tensor:
    """z̃⁰ of the MLP baselines: z⁰, time index (scaled) and entity parameter."""
    return torch.cat([batch.x, batch.time[:, None] / 10.0, batch.entity], dim=1)


class ConflictMLP(nn.Module):
    """``MLP(z̃⁰ᵢ, A, C)`` with A padded (or cut) to ``max_len`` actions."""

    def __init__(self, hidden: int = 64, max_len: int = 10):
        super().__init__()
        self.max_len = max_len
        self.net = nn.Sequential(
            nn.Linear(FEATURE_DIM + 5 + max_len * TOKEN_DIM + SCENE_DIM, hidden), nn.ReLU(),
            nn.Linear(hidden, hidden), nn.ReLU(), nn.Linear(hidden, 1))

    def forward(self, batch: Batch) -> torch.Tensor:
        tok = batch.tokens[:, :self.max_len]
        if tok.shape[1] < self.max_len:
            tok = torch.cat([tok, tok.new_zeros(tok.shape[0], self.max_len - tok.shape[1],
                                                TOKEN_DIM)], dim=1)
        plan = tok.reshape(tok.shape[0], -1)[batch.node_graph]
        ctx = batch.scene[batch.node_graph]
        return self.net(torch.cat([_node_input(batch), plan, ctx], dim=1)).squeeze(-1)


class ConflictMLPSeq(nn.Module):
    """``MLP(z̃⁰ᵢ, GRU(A), C)``."""

    def __init__(self, hidden: int = 64):
        super().__init__()
        self.gru = nn.GRU(TOKEN_DIM, hidden, batch_first=True)
        self.net = nn.Sequential(nn.Linear(FEATURE_DIM + 5 + hidden + SCENE_DIM, hidden),
                                 nn.ReLU(), nn.Linear(hidden, hidden), nn.ReLU(),
                                 nn.Linear(hidden, 1))

    def forward(self, batch: Batch) -> torch.Tensor:
        packed = nn.utils.rnn.pack_padded_sequence(batch.tokens, batch.lengths.clamp(min=1),
                                                   batch_first=True, enforce_sorted=False)
        _, h = self.gru(packed)
        plan = h[-1][batch.node_graph]
        ctx = batch.scene[batch.node_graph]
        return self.net(torch.cat([_node_input(batch), plan, ctx], dim=1)).squeeze(-1)


#: model name (the MODELS table's) -> class
MODEL_CLASSES = {"gnn": ConflictGNN, "mlp": ConflictMLP, "mlp_seq": ConflictMLPSeq}


def build_model(name: str, hyper: Mapping, types: Sequence[tuple[str, int]]) -> nn.Module:
    """A fresh model of ``name`` with the hyper-parameters ``hyper`` (a model file's)."""
    if name == "gnn":
        return ConflictGNN(types, hidden=int(hyper["hidden"]), message=int(hyper["message"]),
                           iterations=int(hyper["iterations"]))
    if name == "mlp":
        return ConflictMLP(hidden=int(hyper["hidden"]), max_len=int(hyper["max_len"]))
    return ConflictMLPSeq(hidden=int(hyper["hidden"]))
