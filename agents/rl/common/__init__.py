"""Pieces shared by the RL algorithm families: features extractor, configuration, training
environments, logs, checkpoints, the training loop and the acting policy of a saved model."""
