"""A scenario's ``start_time``: ISO 8601 date-times to and from ns since the epoch."""

import datetime
from typing import Any, Callable, Optional

from usv_sim.sim.scenario.schema import DEFAULT_START_TIME, ScenarioError


def parse_start_time(text: Any, error: Optional[Callable[[str], Exception]] = None) -> int:
    """
    Return an ISO 8601 date-time (``2025-01-01T12:00:00Z``; naive = UTC) as ns since the epoch.

    A ``datetime`` is accepted too (YAML reads an unquoted date-time as one).

    :raises ScenarioError: (or ``error(what)``) not a date-time, or before 1970.
    """
    def fail(what: str) -> Exception:
        return error(what) if error is not None else ScenarioError(f'start_time: {what}')
    try:
        if isinstance(text, datetime.datetime):
            when = text
        elif isinstance(text, str):
            when = datetime.datetime.fromisoformat(text.strip())
        else:
            raise ValueError(text)
    except ValueError:
        raise fail(f'expected an ISO 8601 date-time like {DEFAULT_START_TIME}, '
                   f'got {text!r}') from None
    if when.tzinfo is None:
        when = when.replace(tzinfo=datetime.timezone.utc)
    delta = when - datetime.datetime(1970, 1, 1, tzinfo=datetime.timezone.utc)
    if delta.total_seconds() < 0:
        raise fail(f'must not be before 1970-01-01, got {text!r}')
    return (delta.days * 86400 + delta.seconds) * 1_000_000_000 + delta.microseconds * 1000


def format_start_time(start_ns: int) -> str:
    """Return ns since the epoch as an ISO 8601 UTC date-time (the inverse of parse)."""
    sec, ns = divmod(int(start_ns), 1_000_000_000)
    when = datetime.datetime.fromtimestamp(sec, datetime.timezone.utc)
    text = when.strftime('%Y-%m-%dT%H:%M:%S')
    return text + (f'.{ns:09d}'.rstrip('0') if ns else '') + 'Z'
