"""The numpy backend: a program as calls on arrays of one chunk of configurations.

Every operation writes into a preallocated buffer, reused once its value is
dead: fresh temporaries would make the allocator return and re-fault memory
on every operation (1000 ns per configuration against 85 measured).
"""

import numpy as np

from .program import operands
from .source import compile_kernel


def render_numpy(program, name):
    """Source of ``name(q0, ..., out, buffers)`` on arrays of one length.

    ``out`` is ``(m, outputs)``; ``buffers`` holds ``buffer_count`` arrays of
    length ``m``, reused once a value is dead. Returns the function, whose
    ``buffer_count`` attribute says how many buffers it needs.
    """
    statements = program.live()
    last_use = {}
    for index, (target, op, args) in enumerate(statements):
        for var in operands(op, args):
            last_use[var] = index
    free, where, lines = [], {}, []
    buffers = 0
    scratch = "s"

    def loc(var):
        return where.get(var, var)

    def release(op, args, index):
        for var in operands(op, args):
            if last_use[var] == index and var in where:
                free.append(where.pop(var))

    for index, (target, op, args) in enumerate(statements):
        if op == "out":
            j, value = args
            column = f"out[:, {j}]"
            if isinstance(value, float):
                lines.append(f"{column} = {value!r}")
            elif value[0] == 1.0:
                lines.append(f"copyto({column}, {loc(value[1])})")
            else:
                lines.append(f"multiply({loc(value[1])}, {value[0]!r}, "
                             f"out={column})")
            release(op, args, index)
            continue
        # A single array call may write over an operand that dies here; a
        # sum of several calls may not, so it takes its buffer first.
        single_call = op != "sum"
        located = {var: loc(var) for var in operands(op, args)}
        if single_call:
            release(op, args, index)
        if free:
            buffer = free.pop()
        else:
            buffer = f"b{buffers}"
            buffers += 1
        lines.extend(_numpy_statement(op, args, buffer, scratch,
                                      located.__getitem__))
        if not single_call:
            release(op, args, index)
        where[target] = buffer
    unpack = (f"    {', '.join(f'b{i}' for i in range(buffers))}, s = buffers\n"
              if buffers else "    s = buffers[0]\n")
    body = "".join(f"    {line}\n" for line in lines)
    arguments = ", ".join(program.inputs + ["out", "buffers"])
    source = (f"def {name}({arguments}):\n"
              f"{unpack}{body}")
    function = compile_kernel(source, name, {
        "cos": np.cos, "sin": np.sin, "multiply": np.multiply, "add": np.add,
        "subtract": np.subtract, "copyto": np.copyto})
    function.buffer_count = buffers + 1
    return function


def _numpy_statement(op, args, buffer, scratch, loc):
    """Array calls that compute one statement into ``buffer``."""
    if op == "mul":
        return [f"multiply({loc(args[0])}, {loc(args[1])}, out={buffer})"]
    if op in ("cos", "sin"):
        return [f"{op}({loc(args[0])}, out={buffer})"]
    terms, const = args
    if not terms:
        return [f"{buffer}[...] = {const!r}"]
    (coef, first), rest = terms[0], terms[1:]
    lines = []
    if coef != 1.0:
        lines.append(f"multiply({loc(first)}, {coef!r}, out={buffer})")
        current = buffer
    else:
        current = loc(first)
    for coef, var in rest:
        operand = loc(var)
        if abs(coef) != 1.0:
            lines.append(f"multiply({operand}, {abs(coef)!r}, out={scratch})")
            operand = scratch
        ufunc = "subtract" if coef < 0 else "add"
        lines.append(f"{ufunc}({current}, {operand}, out={buffer})")
        current = buffer
    if const != 0.0 or current != buffer:
        lines.append(f"add({current}, {const!r}, out={buffer})")
    return lines


BATCH_CHUNK = 8192
"""Configurations per numpy pass: large enough that numpy's per-call cost is
small, small enough that the working set stays in cache."""


def run_batch(kernel, values, width):
    """``kernel`` (a ``render_numpy`` function) over rows of ``values`` ``(N, k)``.

    Returns ``(N, width)``.
    """
    count = values.shape[0]
    out = np.empty((count, width))
    # Strided views: each input is read once, and a transposed copy would
    # cost more than the strided reads (11 against 4 ns per configuration).
    columns = values.T
    chunk = max(1, min(BATCH_CHUNK, count))
    buffers = [np.empty(chunk) for _ in range(kernel.buffer_count)]
    for start in range(0, count, chunk):
        stop = min(start + chunk, count)
        if stop - start != chunk:
            buffers = [b[:stop - start] for b in buffers]
        kernel(*columns[:, start:stop], out[start:stop], buffers)
    return out
