"""Command-line experiments (``python -m experiments.NAME``) that reproduce the papers' results."""
