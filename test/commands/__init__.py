"""Tests of the escooter-stability subcommands in escooter_stability.commands."""
