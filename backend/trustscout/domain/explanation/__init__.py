"""Explanations: Jinja2 templates rendered from a context of the model's own numbers."""
