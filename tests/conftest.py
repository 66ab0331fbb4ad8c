import os

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")  # before numpy: see cli.py

import matplotlib
import pytest
from hypothesis import settings

# CI runs the property tests on the same examples every time (HYPOTHESIS_PROFILE=ci in
# .ci/run), so that a landing does not hang on a new random example; by hand they draw
# new ones, to find what the fixed ones miss.
settings.register_profile("ci", derandomize=True, deadline=None, print_blob=True)
settings.load_profile(os.environ.get("HYPOTHESIS_PROFILE", "default"))

matplotlib.use("Agg")
os.environ.setdefault("MPLBACKEND", "Agg")


@pytest.fixture
def rng():
    import numpy as np

    return np.random.default_rng(12345)
