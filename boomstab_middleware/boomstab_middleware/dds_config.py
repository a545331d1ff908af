"""Configuration of the DDS backend: ROS environment variables, the Cyclone DDS XML, errors.

Part of the DDS backend (:mod:`boomstab_middleware.dds_backend`).
"""

from __future__ import annotations

import enum
import os

from boomstab_middleware.cyclone_uri import UserConfigError, read_user_config

DISCOVERY_TOPIC = 'ros_discovery_info'  # rmw_dds_common's graph topic (no 'rt' prefix)
DISCOVERY_TYPE = 'rmw_dds_common/msg/ParticipantEntitiesInfo'
MAX_DOMAIN_ID = 232  # rcl's limit: the RTPS port mapping overflows 16 bits above it


class MiddlewareError(RuntimeError):
    """A DDS entity could not be created or used (the message says which and why)."""


class DiscoveryRange(enum.Enum):
    """``ROS_AUTOMATIC_DISCOVERY_RANGE`` values (rmw_discovery_options_t)."""

    LOCALHOST = 'LOCALHOST'
    SUBNET = 'SUBNET'
    OFF = 'OFF'
    SYSTEM_DEFAULT = 'SYSTEM_DEFAULT'



def domain_id_from_env() -> int:
    """``ROS_DOMAIN_ID`` (default 0).

    Raises:
        MiddlewareError: Not an integer in [0, 232].
    """
    text = os.environ.get('ROS_DOMAIN_ID', '').strip()
    if not text:
        return 0
    try:
        domain_id = int(text)
    except ValueError:
        raise MiddlewareError(f"ROS_DOMAIN_ID='{text}': not an integer") from None
    if not 0 <= domain_id <= MAX_DOMAIN_ID:
        raise MiddlewareError(f'ROS_DOMAIN_ID={domain_id}: must be in [0, {MAX_DOMAIN_ID}]')
    return domain_id


def discovery_range_from_env() -> DiscoveryRange:
    """``ROS_AUTOMATIC_DISCOVERY_RANGE``; LOCALHOST when unset.

    ROS 2 Jazzy defaults to SUBNET: this backend keeps a simulation off the network unless
    asked. The deprecated
    ``ROS_LOCALHOST_ONLY=1`` also means LOCALHOST.

    Raises:
        MiddlewareError: An unknown value.
    """
    text = os.environ.get('ROS_AUTOMATIC_DISCOVERY_RANGE', '').strip().upper()
    if not text or os.environ.get('ROS_LOCALHOST_ONLY', '').strip() == '1':
        return DiscoveryRange.LOCALHOST
    try:
        return DiscoveryRange(text)
    except ValueError:
        known = ', '.join(item.value for item in DiscoveryRange)
        raise MiddlewareError(
            f"ROS_AUTOMATIC_DISCOVERY_RANGE='{text}': expected one of {known}") from None


def static_peers_from_env() -> list[str]:
    """``ROS_STATIC_PEERS``: ';'-separated host names or addresses."""
    return [peer.strip() for peer in os.environ.get('ROS_STATIC_PEERS', '').split(';')
            if peer.strip()]


def cyclone_config(discovery_range: DiscoveryRange, static_peers: list[str] | None = None,
                   *, user_uri: str | None = None) -> str:
    """Rmw_cyclonedds_cpp's (Jazzy) configuration for a range, composed with the user's own.

    LOCALHOST: multicast off, participant index auto (at most 32 per host), localhost and
    the static peers as unicast discovery peers, and, stricter than rmw, the loopback
    interface only (nothing leaves the host). SUBNET: Cyclone's defaults (multicast
    discovery on the chosen interface) plus static peers. OFF: no multicast and a
    per-process discovery tag. The user's configuration (``user_uri``, default
    ``$CYCLONEDDS_URI``) comes after ours, as rmw appends it, and each of our settings that it
    sets itself is left out (interfaces, multicast, participant index, tag): the user's win.

    Raises:
        MiddlewareError: A ``CYCLONEDDS_URI`` source cannot be read (one line with the fix).
    """
    try:
        user = read_user_config(user_uri)
    except UserConfigError as exc:
        raise MiddlewareError(str(exc)) from None

    def ours(setting: str) -> bool:
        return user is None or not user.overrides(setting)

    peers = list(static_peers or [])
    general = ''
    discovery = ''
    index = ('<ParticipantIndex>auto</ParticipantIndex>'
             '<MaxAutoParticipantIndex>32</MaxAutoParticipantIndex>')
    if discovery_range is DiscoveryRange.LOCALHOST:
        if ours('interfaces'):
            general += '<Interfaces><NetworkInterface address="127.0.0.1"/></Interfaces>'
        if ours('multicast'):
            general += '<AllowMulticast>false</AllowMulticast>'
        peers = ['localhost', *peers]
        discovery = index if ours('participant_index') else ''
    elif discovery_range is DiscoveryRange.OFF:
        if ours('multicast'):
            general += '<AllowMulticast>false</AllowMulticast>'
        if ours('participant_index'):
            discovery += '<ParticipantIndex>none</ParticipantIndex>'
        if ours('tag'):
            discovery += f'<Tag>ros_discovery_off_{os.getpid()}</Tag>'
        peers = []
    elif discovery_range is DiscoveryRange.SUBNET:
        discovery = index if peers and ours('participant_index') else ''
    else:
        peers = []
    if peers:
        discovery += '<Peers>' + ''.join(f'<Peer address="{peer}"/>' for peer in peers) + \
            '</Peers>'
    parts = []
    if general:
        parts.append(f'<General>{general}</General>')
    if discovery:
        parts.append(f'<Discovery>{discovery}</Discovery>')
    config = f'<CycloneDDS><Domain>{"".join(parts)}</Domain></CycloneDDS>' if parts else ''
    if user is not None:
        config = f'{config},{user.uri}' if config else user.uri
    return config


