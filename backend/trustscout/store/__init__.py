"""Storage: SQLAlchemy models, the engine/session factory and repositories.

The only package that touches the database.  Nothing connects at import time: a
``Database`` is built from a URL at start-up.
"""
