"""
Subcommands of ``escooter-stability`` beyond the stability ones, one module each.

Each module has ``register(subparsers, common)``, which :func:`..cli.build_parser`
calls, and the implementation of its subcommand; they use the parsing, output and
error helpers of :mod:`..cli`.
"""
