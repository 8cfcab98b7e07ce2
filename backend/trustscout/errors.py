"""Errors raised below the services for the edges to translate (``NotFound`` → 404).

Here, below every layer that raises them (``export`` raises ``NotFound`` for an unknown
study or list as the services do), so no layer imports upward to raise one.  The services'
own errors (``Conflict``, ``Invalid``, …) subclass ``ServiceError`` in ``services.errors``,
which re-exports these two: code above the services keeps importing from there.
"""

from __future__ import annotations


class ServiceError(Exception):
    pass


class NotFound(ServiceError):
    pass
