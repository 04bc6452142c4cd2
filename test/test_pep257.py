"""Docstring style of the whole package, checked by ament_pep257 (ROS 2 defaults)."""

import os

from ament_pep257.main import main
import pytest

PACKAGE_ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


@pytest.mark.linter
@pytest.mark.pep257
def test_pep257(monkeypatch):
    """Run ament_pep257 on the package, from its root as colcon test does."""
    monkeypatch.chdir(PACKAGE_ROOT)
    rc = main(argv=['.', 'test'])
    assert rc == 0, 'Found code style errors / warnings'
