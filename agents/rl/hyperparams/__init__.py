"""Hyperparameter files, one per algorithm (``<algo>.yaml``), one entry per environment id."""
