"""The children's progress channel: one marked JSON object per line on stdout.

A node run under the bringup tells it how far it is and what it needs in lines
``boomstab-event: {"event": "<kind>", ...}`` (:func:`emit_event`); the bringup reads those
and nothing else of a child's output (:func:`parse_event`), so the human-readable log lines
beside them can change freely. The kinds and their fields:

- ``recorder_ready`` (recorder, every subscription matched);
- ``recorder_progress``: ``t_s`` (newest step fully written, s; null before the first),
  ``messages`` (received so far);
- ``recorded``: ``counts`` (messages written per topic, when the bag is closed);
- ``kill_request``: ``node``, ``before_step`` (the plant waits for SIGUSR1 after the kill);
- ``controller_gap``: ``gap_s`` (wall s without a valve command), ``closed_centre_steps``;
- ``deadlines``: the fields of ``boomstab_sim.core.deadlines.DeadlineSummary.as_dict`` (the
  real-time plant's account at its end).
"""

from __future__ import annotations

import json
import sys
from typing import Any

__all__ = ['EVENT_PREFIX', 'emit_event', 'parse_event']

EVENT_PREFIX = 'boomstab-event: '


def emit_event(event: str, **fields: Any) -> None:
    """Print one event line on stdout (flushed: the bringup reads it as it comes)."""
    print(EVENT_PREFIX + json.dumps({'event': event, **fields}, allow_nan=True), flush=True,
          file=sys.stdout)


def parse_event(line: str) -> dict[str, Any] | None:
    """The event of a line, or None for any other line.

    Raises:
        ValueError: A marked line whose JSON is not an object with an ``event`` string.
    """
    text = line.strip()
    if not text.startswith(EVENT_PREFIX):
        return None
    try:
        event = json.loads(text[len(EVENT_PREFIX):])
    except json.JSONDecodeError as exc:
        raise ValueError(f'malformed event line {text!r}: {exc}') from exc
    if not isinstance(event, dict) or not isinstance(event.get('event'), str):
        raise ValueError(f'malformed event line {text!r}: no "event" kind')
    return event
