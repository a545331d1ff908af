"""ROS 2 names: validation, expansion against a node's namespace, and the DDS topic mapping.

Rules follow the ROS 2 design article "Topic and Service name mapping to DDS" as rcl applies
them: tokens of ``[A-Za-z0-9_]`` not starting with a digit, separated by single ``/``;
``~`` expands to the node's fully qualified name; relative names are prefixed with the
namespace; the DDS topic of ``/a/b`` is ``rt/a/b``.
"""

from __future__ import annotations

import re

__all__ = [
    'RosNameError',
    'dds_topic_name',
    'expand_topic_name',
    'fully_qualified_node_name',
    'normalize_type_name',
    'validate_namespace',
    'validate_node_name',
]

_TOKEN = re.compile(r'[A-Za-z_][A-Za-z0-9_]*\Z')
ROS_TOPIC_PREFIX = 'rt'


class RosNameError(ValueError):
    """An invalid ROS node name, namespace or topic name."""


def validate_node_name(name: str) -> str:
    """Return ``name`` if it is a valid ROS node name.

    Raises:
        RosNameError: It is empty or not one token of letters, digits and underscores.
    """
    if not isinstance(name, str) or not _TOKEN.match(name):
        raise RosNameError(
            f"node name '{name}': must be letters, digits and underscores, not starting "
            'with a digit')
    return name


def validate_namespace(namespace: str) -> str:
    """Return the namespace normalised to start with '/' and not end with one (root is '/').

    Raises:
        RosNameError: A token is invalid.
    """
    if not isinstance(namespace, str):
        raise RosNameError(f'namespace {namespace!r}: must be a string')
    stripped = namespace.strip('/')
    if not stripped:
        return '/'
    for token in stripped.split('/'):
        if not _TOKEN.match(token):
            raise RosNameError(
                f"namespace '{namespace}': token '{token}' must be letters, digits and "
                'underscores, not starting with a digit, separated by single /')
    return '/' + stripped


def fully_qualified_node_name(namespace: str, name: str) -> str:
    """``/boom`` + ``plant_node`` -> ``/boom/plant_node``."""
    namespace = validate_namespace(namespace)
    validate_node_name(name)
    return f'/{name}' if namespace == '/' else f'{namespace}/{name}'


def expand_topic_name(topic: str, *, namespace: str, node_name: str) -> str:
    """Expand a topic name to its fully qualified form.

    Args:
        topic: Absolute (``/clock``), relative (``work_port/extend/pressure``) or private
            (``~/state``).
        namespace: The node's namespace.
        node_name: The node's name.

    Raises:
        RosNameError: The name is invalid.
    """
    if not isinstance(topic, str) or not topic:
        raise RosNameError(f'topic name {topic!r}: must be a non-empty string')
    namespace = validate_namespace(namespace)
    if topic == '~' or topic.startswith('~/'):
        expanded = fully_qualified_node_name(namespace, node_name) + topic[1:]
    elif topic.startswith('/'):
        expanded = topic
    else:
        expanded = ('' if namespace == '/' else namespace) + '/' + topic
    if expanded.endswith('/') or '//' in expanded:
        raise RosNameError(f"topic name '{topic}': empty token (double or trailing '/')")
    for token in expanded[1:].split('/'):
        if not _TOKEN.match(token):
            raise RosNameError(
                f"topic name '{topic}': token '{token}' must be letters, digits and "
                'underscores, not starting with a digit')
    return expanded


def dds_topic_name(fully_qualified: str) -> str:
    """``/boom/work_port/extend/pressure`` -> ``rt/boom/work_port/extend/pressure``.

    Raises:
        RosNameError: The name is not fully qualified.
    """
    if not fully_qualified.startswith('/'):
        raise RosNameError(f"topic name '{fully_qualified}': must be fully qualified")
    return ROS_TOPIC_PREFIX + fully_qualified


def normalize_type_name(name: str) -> str:
    """Return the full ROS 2 interface name ``pkg/msg/Name``.

    Accepts ``pkg/msg/Name``, ``pkg/Name`` and ``pkg.msg.Name``.

    Raises:
        ValueError: The name has not one of those shapes.
    """
    parts = name.replace('.', '/').split('/')
    if len(parts) == 2:
        parts = [parts[0], 'msg', parts[1]]
    if len(parts) != 3 or parts[1] != 'msg' or not all(parts):
        raise ValueError(f"message type '{name}': expected 'package/msg/Name'")
    return '/'.join(parts)
