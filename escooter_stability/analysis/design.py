"""Design maps: the self-stable speed interval over a grid of two parameters."""

DesignMap = None


def design_map(*args, **kwargs):
    """Not written yet."""
    raise NotImplementedError
