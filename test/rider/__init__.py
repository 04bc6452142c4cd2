"""Tests of escooter_stability.rider, one module per module of the package."""
