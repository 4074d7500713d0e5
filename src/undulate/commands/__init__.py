"""Subcommands of the ``undulate`` command line, one module each with ``add_args`` and ``run``."""
