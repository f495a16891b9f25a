"""The system room: child processes and readings of /proc.

``processes`` starts programs so that they are stopped with everything they
started, however a run ends; the render, the benchmarks and the tests use
it. Imports nothing of ours. A new helper about processes or the machine
goes here.
"""
