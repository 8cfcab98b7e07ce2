"""Learning robots: model-based and model-free RL, experience data and policy matching.

Pure functions over the robot's JSON-able state; randomness comes in as a generator.
"""
