"""Deep Generative Constraint Sampling (thesis ch. 8): learned warm starts for keyframe NLPs.

Torch-free: :mod:`~ftamp.learning.dgcs.scenes` (the scenarios' scenes and the image τ),
:mod:`~ftamp.learning.dgcs.generators` (the dataset generators), :mod:`~ftamp.learning.dgcs.evaluate`
(the thesis' metrics; a model method imports torch when it is built). With torch:
:mod:`~ftamp.learning.dgcs.torch_factors` (the analytic term's factors),
:mod:`~ftamp.learning.dgcs.models` (Big and Structured NN), :mod:`~ftamp.learning.dgcs.train`
(WGAN-GP training, the trainers of :data:`ftamp.learning.registry.MODELS`, loading).
This package imports none of them.
"""
