"""Subcommands of the ``bento-gym`` command line, one module each (see :mod:`bento_gym.cli`)."""
