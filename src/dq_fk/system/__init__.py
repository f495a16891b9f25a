"""The system room: child processes and readings of /proc.

``processes`` starts programs so that they are stopped with everything they
started, however a run ends (``Children``; the render, the benchmarks and
the tests all use it); ``proc`` reads the process table, CPU time and memory
from /proc; ``ports`` finds a free port on 127.0.0.1. Imports nothing of
ours. A new helper about processes or the machine goes here.
"""
