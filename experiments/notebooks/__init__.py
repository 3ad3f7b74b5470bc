"""Notebooks (shipped as package data): ``compare_agents.ipynb`` compares every agent's results."""
