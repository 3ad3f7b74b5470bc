"""Many-sensor placement: candidates, tasks, coverage, symmetry, NSGA-II and design files."""
