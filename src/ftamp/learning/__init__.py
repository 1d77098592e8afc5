"""The learning layer: generated datasets, model files and the learned samplers built on them.

This package and the modules named here import no torch (numpy only), so that listing datasets
and models, reading a dataset or a model file's manifest stay light; the models and trainers
(e.g. :mod:`ftamp.learning.dgcs`) import torch and are reached by name through the tables of
:mod:`ftamp.learning.registry`.

* :mod:`ftamp.learning.registry` -- :data:`DATASETS` / :data:`MODELS` (name -> spec).
* :mod:`ftamp.learning.datasets` -- :func:`generate` (resumable, through :mod:`ftamp.runner`),
  :func:`open_dataset` / :class:`Dataset`, :class:`Manifest`.
* :mod:`ftamp.learning.modelfile` -- :func:`save_model` / :func:`load_model` (``.npz`` + a JSON
  manifest).
"""

from ftamp.learning.datasets import (Dataset, GenerationError, Manifest, generate, item_seed,
                                     open_dataset)
from ftamp.learning.modelfile import load_model, partial_path, save_model
from ftamp.learning.registry import (DATASETS, MODELS, DatasetSpec, ModelSpec, dataset_spec,
                                     model_spec)

__all__ = ["DATASETS", "MODELS", "Dataset", "DatasetSpec", "GenerationError", "Manifest",
           "ModelSpec", "dataset_spec", "generate", "item_seed", "load_model", "model_spec",
           "open_dataset", "partial_path", "save_model"]
