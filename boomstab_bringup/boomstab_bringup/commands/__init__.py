"""Subcommands of ``boomstab``: one module each, discovered by :mod:`boomstab_bringup.cli`."""
