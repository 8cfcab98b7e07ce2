"""Benchmarks: ``make bench`` runs every ``bench/bench_*.py`` module's ``main()``.

Figures are medians over many repeats (these machines are shared and noisy); record them
with the machine notes in BENCHMARKS.md.  Never assert on time in tests.
"""
