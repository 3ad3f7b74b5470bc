from __future__ import annotations

import pytest

from envs.team import register_region_model
from tests.team.world_fixtures import BoxRegions, tiny_config

register_region_model("test_boxes", lambda seed: BoxRegions())


@pytest.fixture(scope="session")
def tiny(tmp_path_factory):
    return tiny_config(tmp_path_factory.mktemp("team"))
