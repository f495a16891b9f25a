"""Readings of /proc: the process table, a process's parent, CPU time and
resident memory, and the busy CPU time of the whole machine.

Linux only, no psutil. A process is told apart from a later one with the
same pid by its start time (field 22 of ``/proc/<pid>/stat``).
"""

import math
import os

CLOCK_TICKS = os.sysconf("SC_CLK_TCK")


def _stat_fields(pid):
    """The fields of ``/proc/<pid>/stat`` after the command name: the
    first is the state (field 3 of proc(5)). OSError if it is gone."""
    with open(f"/proc/{pid}/stat", "rb") as stream:
        stat = stream.read().decode("ascii", "replace")
    # The command name, in parentheses, may itself hold spaces and ')'.
    return stat[stat.rfind(")") + 2:].split()


def process_table():
    """``{pid: (ppid, start time, state)}`` of every process."""
    table = {}
    for entry in os.listdir("/proc"):
        if not entry.isdigit():
            continue
        try:
            fields = _stat_fields(entry)
        except OSError:
            continue
        if len(fields) > 19:
            table[int(entry)] = (int(fields[1]), int(fields[19]), fields[0])
    return table


def descendants(pid, table=None):
    """``{pid: start time}`` of the living (not zombie) processes below ``pid``."""
    table = process_table() if table is None else table
    children = {}
    for child, (parent, _, _) in table.items():
        children.setdefault(parent, []).append(child)
    found, stack = {}, [pid]
    while stack:
        for child in children.get(stack.pop(), ()):
            if child not in found and table[child][2] != "Z":
                found[child] = table[child][1]
                stack.append(child)
    return found


def still_alive(processes):
    """The ``{pid: start time}`` entries that are still the same living process."""
    table = process_table()
    return {pid: start for pid, start in processes.items()
            if pid in table and table[pid][1] == start and table[pid][2] != "Z"}


def parent_pid(pid):
    return int(_stat_fields(pid)[1])


def cpu_seconds(pid):
    """utime + stime of a process (all its threads), in seconds."""
    fields = _stat_fields(pid)
    return (int(fields[11]) + int(fields[12])) / CLOCK_TICKS


def machine_cpu_seconds():
    """Busy CPU seconds of the whole machine, all cores (``/proc/stat``)."""
    with open("/proc/stat") as stream:
        fields = [int(v) for v in stream.readline().split()[1:]]
    # user nice system idle iowait irq softirq steal (guest is inside user)
    return (sum(fields[:8]) - fields[3] - fields[4]) / CLOCK_TICKS


def rss_mib(pid):
    """Resident memory (VmRSS) of a process in MiB; NaN if not stated."""
    with open(f"/proc/{pid}/status") as stream:
        for line in stream:
            if line.startswith("VmRSS:"):
                return int(line.split()[1]) / 1024.0
    return math.nan
