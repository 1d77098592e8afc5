"""Learning which variables of a factored NLP lie in a minimal infeasible subgraph (thesis
ch. 9): the GNN of the Factored-NLP Planner's conflict extraction, its baselines and data.

torch-free (numpy): :mod:`.graph` (the typed graph of a keyframe NLP), :mod:`.problems`
(random scenes and plans), :mod:`.labels` (minimal conflicts, checked minimal), :mod:`.data`
(the dataset generator ``conflict_item``). With torch: :mod:`.models` (GNN, MLP, MLP-SEQ),
:mod:`.train` (trainers, model files, prediction), :mod:`.proposer` (the planner's conflict
proposer). Nothing here imports torch until one of the last three is imported.
"""
