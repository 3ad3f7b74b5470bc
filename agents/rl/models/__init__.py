"""Trained models shipped with the package, one folder each (``model.zip`` + ``config.yaml``);
load one by folder name, e.g. ``RLPolicyScheduler(model="ppo_LadderScan")``."""
