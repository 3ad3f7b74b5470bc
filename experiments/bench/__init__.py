"""Performance benchmarks; each prints its headline figure last as ``metric=value``."""
