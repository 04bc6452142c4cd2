"""The paper's stability studies (Figs. 9-17)."""

Curve = Study = None
STUDIES = {}


def run_study(name, **kwargs):
    """Not written yet."""
    raise NotImplementedError
