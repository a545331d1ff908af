"""Bringup, recording, replay, reports and the ``boomstab`` command line."""
