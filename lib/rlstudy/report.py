"""placeholder: filled in by its own issue."""

from typing import Any


def add_parser(sub: Any) -> None:
    return None
