"""Code style of the whole package, checked by ament_flake8 (ROS 2 defaults)."""

import os

from ament_flake8.main import main_with_errors
import pytest

PACKAGE_ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


@pytest.mark.flake8
@pytest.mark.linter
def test_flake8(monkeypatch):
    """Run ament_flake8 on the package, from its root as colcon test does."""
    monkeypatch.chdir(PACKAGE_ROOT)
    rc, errors = main_with_errors(argv=[])
    assert rc == 0, \
        'Found %d code style errors / warnings:\n' % len(errors) + \
        '\n'.join(errors)
