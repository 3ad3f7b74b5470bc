"""Package data: the shipped robot URDF and its generator."""
