"""Tests of escooter_stability.analysis, one module per module of the package."""
