"""Schedulers for many-camera robots, RL baselines, and the SOM team planner."""
