"""TrustScout: a web platform for human-robot trust experiments."""

__version__ = "0.1.0"
