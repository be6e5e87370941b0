"""Shared fixtures of the model tests (no simulator needed)."""

import numpy as np
import pytest

from tanspace.model.spec import DEFAULT, NARROW


@pytest.fixture(params=[DEFAULT, NARROW], ids=lambda s: s.tag)
def spec(request):
    return request.param


@pytest.fixture
def rng():
    return np.random.default_rng(20111210)
