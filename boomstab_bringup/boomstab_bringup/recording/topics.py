"""Which topics a recording holds, as one-line specs a ROS parameter (a string array) can carry.

A spec is ``"<topic> <type> [reliable|best_effort] [depth] [step] [publishers=N]"``, e.g.
``"work_port/extend/pressure sensor_msgs/msg/FluidPressure reliable 10 step"``:

- ``topic``: ROS name; relative names resolve against the recorder's namespace;
- ``type``: ``pkg/msg/Name``;
- reliability and history depth: the QoS the *publisher* offers (written to metadata.yaml as
  its offered QoS; the recorder subscribes with the same reliability and keeps every sample);
  default ``reliable 10`` (rmw_qos_profile_default);
- ``step``: the topic carries exactly one stamped message per lockstep step, so it takes part
  in the recorder's progress (the newest step written on every such topic);
- ``publishers=N``: how many publishers the recorder waits for before it reports ready
  (default 1; ``/diagnostics`` has one per node).
"""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import dataclass

from boomstab_middleware.names import normalize_type_name

__all__ = ['TopicSpec', 'format_topic_spec', 'parse_topic_spec', 'parse_topic_specs']

_RELIABILITY = ('reliable', 'best_effort')


@dataclass(frozen=True, kw_only=True)
class TopicSpec:
    """One recorded topic.

    Attributes:
        name: ROS topic name (relative or absolute).
        msgtype: ``pkg/msg/Name``.
        reliable: The publisher offers RELIABLE (else BEST_EFFORT).
        depth: The publisher's KEEP_LAST history depth.
        step: One message per lockstep step (counts for the recorder's progress).
        publishers: Publishers to wait for before recording starts.
    """

    name: str
    msgtype: str
    reliable: bool = True
    depth: int = 10
    step: bool = False
    publishers: int = 1

    def __post_init__(self) -> None:
        if not self.name or any(ch.isspace() for ch in self.name):
            raise ValueError(f'name: must be a non-empty topic name, got {self.name!r}')
        if normalize_type_name(self.msgtype) != self.msgtype:
            raise ValueError(f"msgtype: expected 'pkg/msg/Name', got {self.msgtype!r}")
        if self.depth < 1:
            raise ValueError(f'depth: must be >= 1, got {self.depth}')
        if self.publishers < 1:
            raise ValueError(f'publishers: must be >= 1, got {self.publishers}')


def parse_topic_spec(text: str) -> TopicSpec:
    """Parse one ``"<topic> <type> [reliable|best_effort] [depth] [step]"`` spec.

    Raises:
        ValueError: The spec has no type, an unknown word, or a bad depth (the message
            quotes the spec).
    """
    words = text.split()
    if len(words) < 2:
        raise ValueError(f"topic spec {text!r}: expected '<topic> <type> [reliable|"
                         "best_effort] [depth] [step] [publishers=N]'")
    reliable, depth, step, publishers = True, 10, False, 1
    for word in words[2:]:
        if word.startswith('publishers=') and word[len('publishers='):].isdigit():
            publishers = int(word[len('publishers='):])
        elif word in _RELIABILITY:
            reliable = word == 'reliable'
        elif word == 'step':
            step = True
        elif word.isdigit():
            depth = int(word)
        else:
            raise ValueError(f'topic spec {text!r}: unknown word {word!r} (expected reliable, '
                             'best_effort, a depth, step or publishers=N)')
    try:
        return TopicSpec(name=words[0], msgtype=normalize_type_name(words[1]),
                         reliable=reliable, depth=depth, step=step, publishers=publishers)
    except ValueError as exc:
        raise ValueError(f'topic spec {text!r}: {exc}') from exc


def parse_topic_specs(texts: Iterable[str]) -> list[TopicSpec]:
    """Parse several specs; a topic named twice is an error.

    Raises:
        ValueError: A bad spec or a duplicate topic.
    """
    specs = [parse_topic_spec(text) for text in texts]
    names = [spec.name for spec in specs]
    duplicates = sorted({name for name in names if names.count(name) > 1})
    if duplicates:
        raise ValueError(f'topic specs: topics named more than once: {", ".join(duplicates)}')
    return specs


def format_topic_spec(spec: TopicSpec) -> str:
    """The one-line form :func:`parse_topic_spec` reads back."""
    words = [spec.name, spec.msgtype, 'reliable' if spec.reliable else 'best_effort',
             str(spec.depth)]
    if spec.step:
        words.append('step')
    if spec.publishers != 1:
        words.append(f'publishers={spec.publishers}')
    return ' '.join(words)
