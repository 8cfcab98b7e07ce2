"""Simulated participants: human models, a bot on the real participant API, and a driver.

Simulation checks a design before real participants are paid for — that each condition's
robot behaves as designed, that the flow has no dead end, that the analysis pipeline
produces its tables.  Its outcomes follow from the human model's parameters, so they are
never an estimate of real effects.
"""
