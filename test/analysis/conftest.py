"""Fixtures of the analysis tests."""

import pytest

from support.analysis_models import model_of


@pytest.fixture(scope='module')
def bicycle():
    """Return the LinearizedModel of the Meijaard et al. (2007) benchmark bicycle."""
    return model_of('meijaard2007-bicycle')
