"""MaskablePPO trained on LadderScan (seed 0, fast config); see agents/rl/RESULTS.md."""
