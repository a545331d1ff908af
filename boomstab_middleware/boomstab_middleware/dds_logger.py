"""The node logger of the DDS backend (rclpy's RcutilsLogger subset on logging).

Part of the DDS backend (:mod:`boomstab_middleware.dds_backend`).
"""

from __future__ import annotations

import logging
import sys


class _NodeLogger:
    """rclpy-style logger (debug/info/warning/warn/error/fatal) over stdlib logging."""

    def __init__(self, name: str) -> None:
        self._logger = logging.getLogger(name)
        self.name = name

    def set_level(self, level: str) -> None:
        self._logger.setLevel({'warn': 'WARNING', 'fatal': 'CRITICAL'}.get(level, level.upper()))

    def debug(self, message: str) -> None:
        self._logger.debug(message)

    def info(self, message: str) -> None:
        self._logger.info(message)

    def warning(self, message: str) -> None:
        self._logger.warning(message)

    warn = warning

    def error(self, message: str) -> None:
        self._logger.error(message)

    def fatal(self, message: str) -> None:
        self._logger.critical(message)


def _configure_logging() -> None:
    root = logging.getLogger('boomstab')
    if not root.handlers and not logging.getLogger().handlers:
        handler = logging.StreamHandler(sys.stderr)
        handler.setFormatter(logging.Formatter('[%(levelname)s] [%(created).6f] [%(name)s]: '
                                               '%(message)s'))
        root.addHandler(handler)
        root.setLevel(logging.INFO)


