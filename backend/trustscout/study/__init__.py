"""The study engine: config schema, conditions, assignment, participant flow (no HTTP, no DB)."""
