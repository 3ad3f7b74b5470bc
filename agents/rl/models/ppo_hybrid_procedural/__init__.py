"""ppo_hybrid trained on procedural train scenes of all seven families with domain randomisation
(seed 0, fast config, k_max = 1); the ``learned`` / ``learned_sampled`` schedulers. See
agents/rl/RESULTS.md, "Learned scheduler on unseen scenes (issue 19)"."""
