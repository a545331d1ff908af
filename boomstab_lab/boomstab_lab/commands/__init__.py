"""The research subcommands of ``boomstab``, registered under the ``boomstab.commands`` group."""
