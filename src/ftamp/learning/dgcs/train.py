"""Training of the DGCS models (WGAN-GP, optionally with the analytic term), and loading them.

The objective of the thesis (ch. 8, eq. "wgan-train"), per module of the network::

    min_G max_D  E D(x_real; τ) - E D(G(z; τ); τ) - λ E (‖∇D(x̂; τ)‖ - 1)²  +  β E ‖φ(G(z; τ); τ)‖²

with ``x̂`` drawn between real and generated samples (the gradient penalty, λ = 10) and ``φ`` the
constraint features of :class:`~ftamp.learning.dgcs.torch_factors.TorchNLP` (only in the
``*_analytic`` models; a structured module's term has the factors on its own variables and its
conditioning: in Pick and Place, Pose for B_2, Grasp for B_1, pick Kin for Q_1, place Kin for
Q_2; in Assembly, the stem's module B_4 | A_3 also the T joint). Every
(instance, solution) pair of the dataset is a training sample; Adam (β = 0.5, 0.9), ``n_critic``
critic steps per generator step.

The trainers of :data:`ftamp.learning.registry.MODELS` are :func:`train_big`,
:func:`train_big_analytic`, :func:`train_structured` and :func:`train_structured_analytic`
(``fn(data, out, *, seed, size, progress)``). They checkpoint into
:func:`~ftamp.learning.modelfile.partial_path` every ``checkpoint_every`` steps and resume from a
checkpoint of the same model, data, seed and configuration (the weights and the step; Adam's
moments start afresh), then write the model file and remove the checkpoint.
"""

from __future__ import annotations

import time
from dataclasses import asdict, dataclass
from pathlib import Path

import numpy as np
import torch

from ftamp.errors import InputError
from ftamp.learning.dgcs.generators import Scenario, scenario_of, scene_from_vector
from ftamp.learning.dgcs.models import NETWORKS, DGCSNet, DiffusionNet
from ftamp.learning.dgcs.torch_factors import TorchNLP
from ftamp.learning.modelfile import load_model, partial_path, save_model

MODEL_NAMES = ("big", "big_analytic", "structured", "structured_analytic", "diffusion")


@dataclass(frozen=True)
class TrainConfig:
    """Hyperparameters; :data:`CONFIGS` has the two sizes."""

    size: str
    steps: int
    batch: int
    lr: float
    n_critic: int = 3
    gp_lambda: float = 10.0
    beta: float = 5.0
    checkpoint_every: int = 200


CONFIGS = {
    "small": TrainConfig("small", steps=300, batch=32, lr=1e-3, n_critic=2),
    "full": TrainConfig("full", steps=20000, batch=64, lr=2e-4, n_critic=5,
                        checkpoint_every=1000),
}


def load_training_data(data) -> dict:
    """The dataset as tensors: ``tau`` (N, 4, 64, 128), the pairs' instance index and solution,
    and the scenes (to rebuild their NLPs)."""
    taus, scenes, inst, xs = [], [], [], []
    for i, (_, item) in enumerate(data):
        taus.append(item["tau"])
        scenes.append(item["scene"])
        for s in np.atleast_2d(item["solutions"]):
            inst.append(i)
            xs.append(s)
    if not xs:
        raise InputError("the dataset has no solutions", source=str(data.root))
    return {"tau": torch.tensor(np.stack(taus), dtype=torch.float32),
            "inst": torch.tensor(inst, dtype=torch.long),
            "x": torch.tensor(np.stack(xs), dtype=torch.float64),
            "scenes": np.stack(scenes)}


def torch_nlp_of(scenario: Scenario, scenes: np.ndarray) -> TorchNLP:
    """The batched analytic features of the scenes' keyframe NLPs."""
    sps = []
    for v in scenes:
        sp = scenario.sampling_problem(scene_from_vector(v))
        if sp is None:
            raise InputError("a scene of the dataset fails its initial-state check",
                             field="scene", value=np.round(v[:7], 3).tolist())
        sps.append(sp)
    return TorchNLP([sp.nlp for sp in sps], scenario.keys)


def _analytic_terms(T: TorchNLP, spec) -> list[int]:
    """The terms of a module: on its variables and its conditioning only, touching its own."""
    own = {T.offsets[k] for k in spec.var}
    return [i for i in T.terms_on(spec.var + spec.cond)
            if any(o in own for o, _ in T.terms[i].cols)]


class Adam:
    """Adam (Kingma & Ba) on a list of parameters. Not ``torch.optim.Adam``: constructing a
    torch optimizer imports ``torch._dynamo`` (5-14 s on this machine), more than a small
    model's whole training."""

    def __init__(self, params, lr: float, betas: tuple[float, float] = (0.5, 0.9),
                 eps: float = 1e-8):
        self.params = [p for p in params if p.requires_grad]
        self.lr, (self.b1, self.b2), self.eps = lr, betas, eps
        self.m = [torch.zeros_like(p) for p in self.params]
        self.v = [torch.zeros_like(p) for p in self.params]
        self.t = 0

    def zero_grad(self) -> None:
        for p in self.params:
            p.grad = None

    @torch.no_grad()
    def step(self) -> None:
        self.t += 1
        c1, c2 = 1 - self.b1 ** self.t, 1 - self.b2 ** self.t
        for p, m, v in zip(self.params, self.m, self.v):
            if p.grad is None:
                continue
            m.mul_(self.b1).add_(p.grad, alpha=1 - self.b1)
            v.mul_(self.b2).addcmul_(p.grad, p.grad, value=1 - self.b2)
            p.addcdiv_(m / c1, (v / c2).sqrt_().add_(self.eps), value=-self.lr)


def _gradient_penalty(part, h, cond, real, fake) -> torch.Tensor:
    eps = torch.rand(real.shape[0], 1)
    xh = (eps * real + (1 - eps) * fake).requires_grad_(True)
    d = part.score_from(h, cond, xh)
    g, = torch.autograd.grad(d.sum(), xh, create_graph=True)
    return ((g.norm(dim=1) - 1) ** 2).mean()


def _state_numpy(net: DGCSNet) -> dict[str, np.ndarray]:
    return {k: v.detach().cpu().numpy() for k, v in net.state_dict().items()}


def build_net(name: str, size: str, scenario: Scenario) -> DGCSNet:
    """The untrained network of a model name, size and scenario."""
    if name not in MODEL_NAMES:
        raise InputError(f"unknown DGCS model (known: {', '.join(MODEL_NAMES)})", field="model",
                         value=name)
    if name == "diffusion":
        return DiffusionNet(NETWORKS[scenario.name]["structured"], scenario.keys, scenario.dims,
                            size)
    kind = "structured" if name.startswith("structured") else "big"
    return DGCSNet(NETWORKS[scenario.name][kind], scenario.keys, scenario.dims, size)


def train(name: str, data, out, *, seed: int = 0, size: str = "small", progress=None,
          config: TrainConfig | None = None) -> dict:
    """Train model ``name`` (one of :data:`MODEL_NAMES`) on ``data`` and write ``out``;
    returns the metrics (module docstring)."""
    if size not in CONFIGS:
        raise InputError("size must be 'small' or 'full'", field="size", value=size)
    cfg = config or CONFIGS[size]
    analytic = name.endswith("_analytic")
    out = Path(out)
    t0 = time.perf_counter()
    if cfg.size == "small":
        torch.set_num_threads(1)   # a small model's tensors gain nothing from intra-op threads
    torch.manual_seed(seed)
    rng = np.random.default_rng(seed)
    scenario = scenario_of(data.manifest.dataset)
    d = load_training_data(data)
    if d["x"].shape[1] != sum(scenario.dims):
        raise InputError(f"the items' solutions have {d['x'].shape[1]} values, the scenario's "
                         f"variables {sum(scenario.dims)}", source=str(data.root),
                         field="solutions", value=data.signature)
    T = torch_nlp_of(scenario, d["scenes"]) if analytic else None
    net = build_net(name, cfg.size, scenario)
    net.mean.copy_(d["x"].mean(0).float())
    net.std.copy_(d["x"].std(0).clamp(min=1e-3).float())
    taus = net.prepare(d["tau"])
    manifest = {"model": name, "signature": scenario.signature, "dataset": data.ref(),
                "seed": int(seed), "config": {**asdict(cfg), "keys": list(scenario.keys),
                                              "dims": list(scenario.dims)}}
    start = 0
    ckpt = partial_path(out)
    if ckpt.is_file():
        man, state = load_model(ckpt, expect_model=name, expect_signature=scenario.signature)
        if all(man.get(k) == manifest[k] for k in ("dataset", "seed", "config")):
            net.load_state_dict({k: torch.tensor(v) for k, v in state.items()})
            start = int(man["metrics"]["step"])
    loop = _train_diffusion if name == "diffusion" else _train_wgan
    metrics = loop(net, cfg, d, taus, rng, start, ckpt, manifest, progress, T)
    metrics.update(train_s=time.perf_counter() - t0, instances=int(len(d["tau"])))
    save_model(out, state=_state_numpy(net), manifest={**manifest, "metrics": metrics})
    if ckpt.is_file():
        ckpt.unlink()
    return metrics


def _train_wgan(net: DGCSNet, cfg: TrainConfig, d: dict, taus: torch.Tensor, rng, start: int,
                ckpt: Path, manifest: dict, progress, T: TorchNLP | None) -> dict:
    """The WGAN-GP loop (module docstring): per step and module ``n_critic`` critic updates and
    one generator update, the analytic term when ``T`` is given."""
    analytic = T is not None
    opts = [(Adam(list(p.g_enc.parameters()) + list(p.gen.parameters()), lr=cfg.lr),
             Adam(list(p.d_enc.parameters()) + list(p.critic.parameters()), lr=cfg.lr))
            for p in net.parts]
    terms = [_analytic_terms(T, p.spec) if analytic else [] for p in net.parts]
    u_all = net.normalise(d["x"].float())
    n_pairs = len(u_all)
    w_est = phi_est = 0.0
    for step in range(start, cfg.steps):
        for part, (g_opt, d_opt), own_terms in zip(net.parts, opts, terms):
            vc, cc = net.cols(part.spec.var), net.cols(part.spec.cond)
            for _ in range(cfg.n_critic):
                idx = torch.as_tensor(rng.integers(0, n_pairs, cfg.batch))
                tau, u = taus[d["inst"][idx]], u_all[idx]
                cond, real = u[:, cc], u[:, vc]
                with torch.no_grad():
                    fake = part.generate(tau, cond, torch.randn(cfg.batch, part.z_dim))
                h = part.encode_critic(tau)
                loss_d = part.score_from(h, cond, fake).mean() - part.score_from(h, cond, real).mean()
                loss = loss_d + cfg.gp_lambda * _gradient_penalty(part, h, cond, real, fake)
                d_opt.zero_grad()
                loss.backward()
                d_opt.step()
            idx = torch.as_tensor(rng.integers(0, n_pairs, cfg.batch))
            inst = d["inst"][idx]
            tau, u = taus[inst], u_all[idx]
            cond = u[:, cc]
            fake = part.generate(tau, cond, torch.randn(cfg.batch, part.z_dim))
            loss_g = -part.score_from(part.encode_critic(tau), cond, fake).mean()
            if analytic and own_terms:
                full = u.clone()
                full[:, vc] = fake
                phi = T.violation_sq(net.denormalise(full), inst, only=own_terms).mean()
                loss_g = loss_g + cfg.beta * phi.float()
                phi_est = float(phi.detach())
            g_opt.zero_grad()
            loss_g.backward()
            g_opt.step()
            w_est = -float(loss_d.detach())
        if progress is not None and (step + 1) % 50 == 0:
            progress({"step": step + 1, "steps": cfg.steps, "wasserstein": w_est,
                      "analytic": phi_est})
        if (step + 1) % cfg.checkpoint_every == 0 and step + 1 < cfg.steps:
            save_model(ckpt, state=_state_numpy(net),
                       manifest={**manifest, "metrics": {"step": step + 1}})
    metrics = {"step": cfg.steps, "wasserstein": w_est, "pairs": int(n_pairs)}
    if analytic:
        metrics["analytic"] = phi_est
    return metrics


def _train_diffusion(net: DiffusionNet, cfg: TrainConfig, d: dict, taus: torch.Tensor, rng,
                     start: int, ckpt: Path, manifest: dict, progress, T=None) -> dict:
    """The diffusion baseline's loop: ε-prediction of the composed denoiser on the joint data,
    ``n_critic + 1`` updates per step — the optimizer updates a WGAN module gets per step
    (its critic's and its generator's), the same training budget — Adam (0.9, 0.999)."""
    opt = Adam(list(net.parameters()), lr=cfg.lr, betas=(0.9, 0.999))
    u_all = net.normalise(d["x"].float())
    n_pairs = len(u_all)
    loss_est = 0.0
    updates = cfg.n_critic + 1
    for step in range(start, cfg.steps):
        for _ in range(updates):
            idx = torch.as_tensor(rng.integers(0, n_pairs, cfg.batch))
            u = u_all[idx]
            t = torch.as_tensor(rng.integers(0, net.steps, cfg.batch))
            noise = torch.randn_like(u)
            pred = net.eps(net.noisy(u, t, noise), t, net.encode(taus[d["inst"][idx]]))
            loss = ((pred - noise) ** 2).mean()
            opt.zero_grad()
            loss.backward()
            opt.step()
            loss_est = float(loss.detach())
        if progress is not None and (step + 1) % 50 == 0:
            progress({"step": step + 1, "steps": cfg.steps, "denoising": loss_est})
        if (step + 1) % cfg.checkpoint_every == 0 and step + 1 < cfg.steps:
            save_model(ckpt, state=_state_numpy(net),
                       manifest={**manifest, "metrics": {"step": step + 1}})
    return {"step": cfg.steps, "denoising": loss_est, "pairs": int(n_pairs),
            "updates": cfg.steps * updates}


def train_diffusion(data, out, *, seed: int, size: str, progress=None) -> dict:
    """The diffusion baseline (beyond the thesis): a denoiser composed over the Structured
    NN's factors (:class:`~ftamp.learning.dgcs.models.DiffusionNet`)."""
    return train("diffusion", data, out, seed=seed, size=size, progress=progress)


def train_big(data, out, *, seed: int, size: str, progress=None) -> dict:
    """Big NN (one generator), WGAN-GP only."""
    return train("big", data, out, seed=seed, size=size, progress=progress)


def train_big_analytic(data, out, *, seed: int, size: str, progress=None) -> dict:
    """Big NN with the analytic term."""
    return train("big_analytic", data, out, seed=seed, size=size, progress=progress)


def train_structured(data, out, *, seed: int, size: str, progress=None) -> dict:
    """Structured NN (p -> t -> q1, q2), WGAN-GP only."""
    return train("structured", data, out, seed=seed, size=size, progress=progress)


def train_structured_analytic(data, out, *, seed: int, size: str, progress=None) -> dict:
    """Structured NN with the analytic term."""
    return train("structured_analytic", data, out, seed=seed, size=size, progress=progress)


def load_net(path, expect_signature: str | None = None) -> tuple[DGCSNet, dict]:
    """A trained network and its manifest from a model file (its signature names the
    scenario; ``expect_signature``: refuse another, naming both)."""
    man, state = load_model(path, expect_signature=expect_signature)
    if man.get("model") not in MODEL_NAMES:
        raise InputError(f"not a DGCS model (model {man.get('model')!r})", source=str(path),
                         field="model", value=man.get("model"))
    net = build_net(man["model"], man["config"]["size"],
                    scenario_of(signature=man.get("signature")))
    net.load_state_dict({k: torch.tensor(v) for k, v in state.items()})
    net.eval()
    return net, man
