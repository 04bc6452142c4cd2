"""Implementations of ``escooter-stability`` subcommands kept out of ``cli.py``."""
