"""SlamConfig: the two fitness thresholds are named apart; the old keys still load."""

from __future__ import annotations

import pytest
from pydantic import ValidationError

from curiousbot.slam import SlamConfig


def test_old_keys_load_into_the_new_names() -> None:
    config = SlamConfig.model_validate(
        {"registration": {"min_fitness": 0.05}, "relocalisation": {"min_fitness": 0.3}}
    )
    assert config.registration.min_inlier_pixel_fraction == 0.05
    assert config.relocalization.min_matched_point_fraction == 0.3


def test_dumped_config_round_trips_under_the_new_names() -> None:
    dumped = SlamConfig().model_dump()
    assert "relocalization" in dumped and "relocalisation" not in dumped
    assert "min_fitness" not in dumped["registration"]
    assert SlamConfig.model_validate(dumped) == SlamConfig()


def test_unknown_keys_are_still_refused() -> None:
    with pytest.raises(ValidationError, match="min_fitnes"):
        SlamConfig.model_validate({"registration": {"min_fitnes": 0.05}})
