"""The DGCS networks (torch): conditional generators and critics on τ, the Big and Structured NN.

A *module* samples one block of variables ``x_var`` given noise ``z``, the masks of τ it may
see and the values of the variables it is conditioned on::

    x_var = G(z, enc(τ[channels]), x_cond),        z ~ N(0, I)

and has a critic ``D(x_var, enc_D(τ[channels]), x_cond)`` (WGAN-GP). Every variable is
standardised with the training data's mean and standard deviation (buffers of the network, so
they travel in the model file).

* **Big NN** (:data:`BIG`): one module for all variables, all four channels of τ.
* **Structured NN** (:data:`STRUCTURED`, :data:`STRUCTURED_HANDOVER`,
  :data:`STRUCTURED_ASSEMBLY`): the chain of the thesis'
  sampling network; for Pick and Place p → t → (q₁, q₂): ``B_2`` (the placement on the goal pad) from depth, goal and
  obstacles; ``B_1`` (the grasp) from depth and the object given ``B_2``; ``Q_1`` (pick) from
  depth, object and obstacles given ``B_1``; ``Q_2`` (place) from depth, goal and obstacles given
  ``B_1`` and ``B_2``. Trained on the data's conditionals (each module with the data's values of
  its conditioning variables), sampled in order.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import torch
from torch import nn

from ftamp.learning.dgcs.scenes import TAU_CHANNELS


@dataclass(frozen=True)
class ModuleSpec:
    """One conditional sampler: its variables, the variables it is conditioned on, the channels
    of τ it sees."""

    var: tuple[str, ...]
    cond: tuple[str, ...]
    channels: tuple[str, ...]


#: the Big NN of Pick and Place: everything at once
BIG = (ModuleSpec(("B_1", "Q_1", "B_2", "Q_2"), (), TAU_CHANNELS),)
#: the Structured NN of Pick and Place (thesis fig. "sampling network": p -> t -> q1, q2)
STRUCTURED = (
    ModuleSpec(("B_2",), (), ("depth", "goal", "obstacles")),
    ModuleSpec(("B_1",), ("B_2",), ("depth", "object")),
    ModuleSpec(("Q_1",), ("B_1",), ("depth", "object", "obstacles")),
    ModuleSpec(("Q_2",), ("B_1", "B_2"), ("depth", "goal", "obstacles")),
)
#: Handover: the placement, Q's grasp, W's grasp, then the configurations (the handover
#: keyframe's two arms together, as its Kin couples them; the idle arms W_1, Q_3 alone)
STRUCTURED_HANDOVER = (
    ModuleSpec(("B_3",), (), ("depth", "goal", "obstacles")),
    ModuleSpec(("B_1",), ("B_3",), ("depth", "object")),
    ModuleSpec(("B_2",), ("B_1", "B_3"), ("depth", "obstacles")),
    ModuleSpec(("Q_1",), ("B_1",), ("depth", "object", "obstacles")),
    ModuleSpec(("Q_2", "W_2"), ("B_1", "B_2"), ("depth", "obstacles")),
    ModuleSpec(("W_3",), ("B_2", "B_3"), ("depth", "goal", "obstacles")),
    ModuleSpec(("W_1",), (), ("depth", "obstacles")),
    ModuleSpec(("Q_3",), (), ("depth", "obstacles")),
)
#: Assembly (thesis fig. "sampling networks", p -> p̃ -> r -> t -> q): the bar's placement A_3
#: (p), the stem's B_4 (p̃) given it (the T joint), each mobile robot at step 0 (its base r with
#: the start arm) given its block's placement, the grasps A_1 (t_q), B_2 (t_w), then the pick
#: and place configurations given grasp, placement and base, and the idle arms (W_1, Q_2, W_3,
#: Q_4: their bases are the robots') together
STRUCTURED_ASSEMBLY = (
    ModuleSpec(("A_3",), (), ("depth", "goal", "obstacles")),
    ModuleSpec(("B_4",), ("A_3",), ("depth", "goal", "obstacles")),
    ModuleSpec(("Q_0",), ("A_3",), TAU_CHANNELS),
    ModuleSpec(("W_0",), ("B_4",), TAU_CHANNELS),
    ModuleSpec(("A_1",), ("A_3", "Q_0"), ("depth", "object")),
    ModuleSpec(("B_2",), ("B_4", "W_0"), ("depth", "object")),
    ModuleSpec(("Q_1",), ("A_1", "Q_0"), ("depth", "object", "obstacles")),
    ModuleSpec(("Q_3",), ("A_1", "A_3", "Q_0"), ("depth", "goal", "obstacles")),
    ModuleSpec(("W_2",), ("B_2", "W_0"), ("depth", "object", "obstacles")),
    ModuleSpec(("W_4",), ("B_2", "B_4", "W_0"), ("depth", "goal", "obstacles")),
    ModuleSpec(("W_1", "Q_2", "W_3", "Q_4"), ("Q_0", "W_0", "Q_1", "W_2", "Q_3", "W_4"),
               ("depth", "obstacles")),
)
#: scenario -> network kind -> modules
NETWORKS = {
    "dgcs_pick_place": {"big": BIG, "structured": STRUCTURED},
    "dgcs_handover": {"big": (ModuleSpec(("B_1", "Q_1", "W_1", "B_2", "Q_2", "W_2", "B_3", "Q_3",
                                          "W_3"), (), TAU_CHANNELS),),
                      "structured": STRUCTURED_HANDOVER},
    "dgcs_assembly": {"big": (ModuleSpec(("Q_0", "W_0", "A_1", "Q_1", "W_1", "B_2", "Q_2", "W_2",
                                          "A_3", "Q_3", "W_3", "B_4", "Q_4", "W_4"), (),
                                         TAU_CHANNELS),),
                      "structured": STRUCTURED_ASSEMBLY},
}

#: network sizes: small (the tests, CPU seconds to minutes) and full (the thesis' budget)
#: (``pool``: τ is average-pooled by this factor before the encoder; 4 gives 16 x 32 pixels of
#: 5 cm, which keeps a small model's training on a CPU within minutes)
SIZES = {
    "small": {"enc": 32, "hidden": 64, "z": 8, "conv": (8, 16, 16), "pool": 4},
    "full": {"enc": 128, "hidden": 256, "z": 16, "conv": (16, 32, 64), "pool": 1},
}


class TauEncoder(nn.Module):
    """Convolutions and a spatial soft-argmax: (B, C, H, W) -> (B, enc) (τ after
    :meth:`DGCSNet.prepare`).

    Two pixel-coordinate channels are appended to the input (CoordConv), one strided and two
    plain convolutions follow, and each feature map of the last one gives its expected image
    position under a softmax over its pixels (the keypoints of deep visuomotor policies) and
    its mean activation: where the object, the goal and the obstacles are is what the samplers
    need, and an average pool would discard it."""

    def __init__(self, in_ch: int, out: int, conv: tuple[int, int, int]):
        super().__init__()
        c1, c2, c3 = conv
        self.net = nn.Sequential(
            nn.Conv2d(in_ch + 2, c1, 5, stride=2, padding=2), nn.LeakyReLU(0.2),
            nn.Conv2d(c1, c2, 3, padding=1), nn.LeakyReLU(0.2),
            nn.Conv2d(c2, c3, 3, padding=1))
        self.head = nn.Sequential(nn.Linear(3 * c3, out), nn.LeakyReLU(0.2))

    def forward(self, tau: torch.Tensor) -> torch.Tensor:
        B, _, H, W = tau.shape
        ys = torch.linspace(-1, 1, H, dtype=tau.dtype).view(1, 1, H, 1).expand(B, 1, H, W)
        xs = torch.linspace(-1, 1, W, dtype=tau.dtype).view(1, 1, 1, W).expand(B, 1, H, W)
        f = self.net(torch.cat([tau, xs, ys], 1))
        b, c, h, w = f.shape
        p = torch.softmax(f.reshape(b, c, h * w), -1).reshape(b, c, h, w)
        gx = torch.linspace(-1, 1, w, dtype=f.dtype)
        gy = torch.linspace(-1, 1, h, dtype=f.dtype)
        kx = (p.sum(2) * gx).sum(-1)
        ky = (p.sum(3) * gy).sum(-1)
        return self.head(torch.cat([kx, ky, f.mean((2, 3))], -1))


def _mlp(n_in: int, n_out: int, hidden: int) -> nn.Sequential:
    return nn.Sequential(nn.Linear(n_in, hidden), nn.LeakyReLU(0.2),
                         nn.Linear(hidden, hidden), nn.LeakyReLU(0.2),
                         nn.Linear(hidden, hidden), nn.LeakyReLU(0.2), nn.Linear(hidden, n_out))


class CondModule(nn.Module):
    """Generator and critic of one :class:`ModuleSpec` (standardised variables in and out)."""

    def __init__(self, spec: ModuleSpec, dims: dict[str, int], size: dict):
        super().__init__()
        self.spec = spec
        self.n_var = sum(dims[k] for k in spec.var)
        self.n_cond = sum(dims[k] for k in spec.cond)
        self.ch = [TAU_CHANNELS.index(c) for c in spec.channels]
        self.z_dim = size["z"]
        self.g_enc = TauEncoder(len(self.ch), size["enc"], size["conv"])
        self.d_enc = TauEncoder(len(self.ch), size["enc"], size["conv"])
        self.gen = _mlp(self.z_dim + size["enc"] + self.n_cond, self.n_var, size["hidden"])
        self.critic = _mlp(self.n_var + size["enc"] + self.n_cond, 1, size["hidden"])

    def generate(self, tau: torch.Tensor, cond: torch.Tensor, z: torch.Tensor) -> torch.Tensor:
        """Standardised samples of the module's variables."""
        return self.generate_from(self.g_enc(tau[:, self.ch]), cond, z)

    def generate_from(self, h: torch.Tensor, cond: torch.Tensor, z: torch.Tensor) -> torch.Tensor:
        """As :meth:`generate` with the generator's encoding ``h`` of τ computed already."""
        return self.gen(torch.cat([z, h, cond], -1))

    def encode_critic(self, tau: torch.Tensor) -> torch.Tensor:
        """The critic's encoding of τ (computed once per batch, shared by its scores)."""
        return self.d_enc(tau[:, self.ch])

    def score_from(self, h: torch.Tensor, cond: torch.Tensor, x: torch.Tensor) -> torch.Tensor:
        """The critic's score of standardised values ``x``."""
        return self.critic(torch.cat([x, h, cond], -1))[:, 0]


class _FlatNet(nn.Module):
    """What every sampler network shares: its modules (one ``part_cls`` per
    :class:`ModuleSpec`), the flat variable vector (keys in ``keys`` order) and its
    standardisation with the training data's mean and standard deviation (buffers, so they
    travel in the model file), and the pooling of τ."""

    def __init__(self, modules: tuple[ModuleSpec, ...], keys: tuple[str, ...],
                 dims: tuple[int, ...], size: str, part_cls):
        super().__init__()
        self.keys, self.dims = tuple(keys), tuple(dims)
        self.specs = tuple(modules)
        dmap = dict(zip(keys, dims))
        self.parts = nn.ModuleList([part_cls(m, dmap, SIZES[size]) for m in modules])
        self.pool = int(SIZES[size]["pool"])
        n = int(sum(dims))
        self.register_buffer("mean", torch.zeros(n))
        self.register_buffer("std", torch.ones(n))
        off = np.cumsum((0,) + tuple(dims))
        self._cols = {k: list(range(off[i], off[i + 1])) for i, k in enumerate(keys)}

    def cols(self, keys) -> list[int]:
        """Columns of the flat vector holding ``keys``."""
        return [c for k in keys for c in self._cols[k]]

    def normalise(self, x: torch.Tensor) -> torch.Tensor:
        return (x - self.mean) / self.std

    def denormalise(self, u: torch.Tensor) -> torch.Tensor:
        return u * self.std + self.mean

    def prepare(self, tau: torch.Tensor) -> torch.Tensor:
        """τ as the encoders take it: average-pooled by the size's ``pool`` factor (training
        prepares the whole dataset once)."""
        return nn.functional.avg_pool2d(tau, self.pool) if self.pool > 1 else tau


class DGCSNet(_FlatNet):
    """A chain of :class:`CondModule` over the flat variable vector (keys in ``keys`` order)."""

    def __init__(self, modules: tuple[ModuleSpec, ...], keys: tuple[str, ...],
                 dims: tuple[int, ...], size: str):
        super().__init__(modules, keys, dims, size, CondModule)

    @torch.no_grad()
    def sample(self, tau: torch.Tensor, n: int, generator: torch.Generator | None = None
               ) -> torch.Tensor:
        """``n`` samples per image: (B, 4, 64, 128) -> (B, n, n_vars), in the variables' units,
        the modules in order (each conditioned on the earlier modules' samples)."""
        B = tau.shape[0]
        t = self.prepare(tau).repeat_interleave(n, 0)
        u = torch.zeros(B * n, int(sum(self.dims)), dtype=tau.dtype)
        for part in self.parts:
            z = torch.randn(B * n, part.z_dim, generator=generator, dtype=tau.dtype)
            cond = u[:, self.cols(part.spec.cond)]
            u[:, self.cols(part.spec.var)] = part.generate(t, cond, z)
        return self.denormalise(u).reshape(B, n, -1)


# -- the diffusion baseline (beyond the thesis) ------------------------------------------------

#: denoising steps of the diffusion baseline, per network size
DIFFUSION_STEPS = {"small": 50, "full": 100}


def cosine_schedule(steps: int, s: float = 0.008) -> tuple[torch.Tensor, torch.Tensor]:
    """(β_t, ᾱ_t), t = 1..steps, of the cosine schedule (Nichol & Dhariwal 2021), float64."""
    t = torch.arange(steps + 1, dtype=torch.float64) / steps
    f = torch.cos((t + s) / (1 + s) * torch.pi / 2) ** 2
    ab = f / f[0]
    beta = (1 - ab[1:] / ab[:-1]).clamp(max=0.999)
    return beta, torch.cumprod(1 - beta, 0)


def _time_features(t: torch.Tensor, steps: int, n: int = 16) -> torch.Tensor:
    """Sinusoidal features of the step index ``t`` (B,) -> (B, n)."""
    freqs = torch.exp(torch.arange(n // 2, dtype=torch.float32) * (-np.log(1000.0) / (n // 2)))
    a = (t.float() / steps * 1000.0)[:, None] * freqs[None]
    return torch.cat([torch.sin(a), torch.cos(a)], -1)


class Denoiser(nn.Module):
    """One factor of the composed denoiser: the noise of its variables (a structured module's
    variables and conditioning) from their noisy values, the step and its channels of τ."""

    def __init__(self, spec: ModuleSpec, dims: dict[str, int], size: dict):
        super().__init__()
        self.spec = spec
        self.n = sum(dims[k] for k in spec.var + spec.cond)
        self.ch = [TAU_CHANNELS.index(c) for c in spec.channels]
        self.enc = TauEncoder(len(self.ch), size["enc"], size["conv"])
        self.net = _mlp(self.n + size["enc"] + 16, self.n, size["hidden"])

    def encode(self, tau: torch.Tensor) -> torch.Tensor:
        return self.enc(tau[:, self.ch])

    def forward(self, u: torch.Tensor, tf: torch.Tensor, h: torch.Tensor) -> torch.Tensor:
        return self.net(torch.cat([u, h, tf], -1))


class DiffusionNet(_FlatNet):
    """A denoising-diffusion sampler composed over the factored structure (in the spirit of
    compositional diffusion constraint solvers): one :class:`Denoiser` per module of the
    Structured NN, over that module's variables *and* its conditioning (the factor that couples
    them); the noise estimate of a variable is the mean of the estimates of the factors that
    hold it. Trained on the joint data (ε-prediction, the cosine schedule), sampled by ancestral
    DDPM steps. The same interface as :class:`DGCSNet` (``sample``, ``prepare``, the
    standardisation buffers)."""

    def __init__(self, modules: tuple[ModuleSpec, ...], keys: tuple[str, ...],
                 dims: tuple[int, ...], size: str):
        super().__init__(modules, keys, dims, size, Denoiser)
        self.steps = DIFFUSION_STEPS[size]
        n = int(sum(dims))
        self._part_cols = [torch.tensor(self.cols(m.var + m.cond)) for m in modules]
        count = torch.zeros(n)
        for c in self._part_cols:
            count[c] += 1
        if (count == 0).any():
            raise ValueError("every variable needs a factor of the composed denoiser")
        self._count = count
        beta, ab = cosine_schedule(self.steps)
        self._beta, self._ab = beta.float(), ab.float()

    def encode(self, tau: torch.Tensor) -> list[torch.Tensor]:
        """Each factor's encoding of (prepared) τ."""
        return [p.encode(tau) for p in self.parts]

    def eps(self, u: torch.Tensor, t: torch.Tensor, hs: list[torch.Tensor]) -> torch.Tensor:
        """The composed noise estimate at noisy standardised values ``u`` (B, n), steps ``t``
        (B,) in 0..steps-1."""
        tf = _time_features(t, self.steps)
        out = torch.zeros_like(u)
        for part, c, h in zip(self.parts, self._part_cols, hs):
            out = out.index_add(1, c, part(u[:, c], tf, h))
        return out / self._count

    def noisy(self, u: torch.Tensor, t: torch.Tensor, noise: torch.Tensor) -> torch.Tensor:
        """``u`` diffused to steps ``t``: √ᾱ u + √(1-ᾱ) ε."""
        ab = self._ab[t][:, None]
        return ab.sqrt() * u + (1 - ab).sqrt() * noise

    @torch.no_grad()
    def sample(self, tau: torch.Tensor, n: int, generator: torch.Generator | None = None
               ) -> torch.Tensor:
        """``n`` samples per image: (B, 4, 64, 128) -> (B, n, n_vars), in the variables' units."""
        B = tau.shape[0]
        t_img = self.prepare(tau).repeat_interleave(n, 0)
        hs = self.encode(t_img)
        m = int(sum(self.dims))
        u = torch.randn(B * n, m, generator=generator, dtype=tau.dtype)
        beta, ab = self._beta, self._ab
        for t in range(self.steps - 1, -1, -1):
            tt = torch.full((B * n,), t, dtype=torch.long)
            e = self.eps(u, tt, hs)
            x0 = ((u - (1 - ab[t]).sqrt() * e) / ab[t].sqrt()).clamp(-6.0, 6.0)
            if t == 0:
                u = x0
                break
            ab_prev = ab[t - 1]
            # the posterior q(u_{t-1} | u_t, x0)
            mean = (ab_prev.sqrt() * beta[t] / (1 - ab[t])) * x0 + \
                ((1 - beta[t]).sqrt() * (1 - ab_prev) / (1 - ab[t])) * u
            var = beta[t] * (1 - ab_prev) / (1 - ab[t])
            u = mean + var.sqrt() * torch.randn(u.shape, generator=generator, dtype=u.dtype)
        return self.denormalise(u).reshape(B, n, -1)
