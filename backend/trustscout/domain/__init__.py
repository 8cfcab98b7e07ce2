"""The robot and its world: pure, deterministic, no I/O.

Nothing here imports web, database, filesystem or clock code; time and randomness
come in as arguments so that every output is reproducible from its inputs.
"""
