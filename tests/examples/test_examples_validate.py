"""Every example study and campaign file is valid (the example tests run them quick)."""

import tomllib
from pathlib import Path

import pytest

from beamparticle.campaigns.resolve import load_campaign
from beamparticle.study import load_study

EXAMPLES = sorted((Path(__file__).resolve().parents[2] / "examples").glob("*.toml"))


def is_campaign(path: Path) -> bool:
    """A campaign file names models and cases instead of a study."""
    return "models" in tomllib.loads(path.read_text(encoding="utf-8"))


@pytest.mark.parametrize("path", EXAMPLES, ids=[p.stem for p in EXAMPLES])
def test_example_validates(path):
    if is_campaign(path):
        for quick in (False, True):
            campaign = load_campaign(path, quick=quick)
            assert campaign.cases and campaign.models
    else:
        config = load_study(path)
        # the loader built the config of the study the file names
        assert config.study == tomllib.loads(path.read_text(encoding="utf-8"))["study"]
