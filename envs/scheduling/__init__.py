"""The sensor-scheduling environment family (``ManySensor/*-v0``)."""

from envs.scheduling.config import default_config, resolve_config
from envs.scheduling.env import SensorSchedulingEnv
from envs.scheduling.model import SchedulingModel

__all__ = ["SchedulingModel", "SensorSchedulingEnv", "default_config", "resolve_config"]
