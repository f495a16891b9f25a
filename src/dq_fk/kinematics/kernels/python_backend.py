"""The Python backend: a program as straight-line code on floats.

For one configuration: plain floats and ``math.cos``/``math.sin`` cost less
than any array call at this size.
"""

import math

from .program import operands
from .source import compile_kernel


def _use_counts(statements):
    counts = {}
    for target, op, args in statements:
        for name in operands(op, args):
            counts[name] = counts.get(name, 0) + 1
    return counts


def _sum_text(terms, const):
    parts = []
    for coef, name in terms:
        body = name if abs(coef) == 1.0 else f"{abs(coef)!r} * {name}"
        parts.append(f"{'-' if coef < 0 else '+'} {body}")
    if const != 0.0 or not parts:
        parts.append(f"{'-' if const < 0 else '+'} {abs(const)!r}")
    text = " ".join(parts)
    return text[2:] if text.startswith("+ ") else text


def _value_text(value):
    if isinstance(value, float):
        return repr(value)
    k, name = value
    return name if k == 1.0 else f"{k!r} * {name}"


def straight_line(program, trigonometry=None):
    """``(lines, outputs)``: the program as assignments and output expressions.

    A variable used once is written into its single use, in parentheses, so
    the arithmetic is the same as the array rendering's. ``trigonometry``,
    if given, maps a ``cos``/``sin`` statement's target to the expression
    that replaces it (a value computed elsewhere).
    """
    statements = program.live()
    counts = _use_counts(statements)
    text = {}
    lines, outputs = [], []

    def ref(var):
        return text.pop(var, var)

    for target, op, args in statements:
        if op == "out":
            value = args[1]
            if isinstance(value, float):
                outputs.append(repr(value))
            else:
                outputs.append(_value_text((value[0], ref(value[1]))))
            continue
        if op == "mul":
            expression = f"{ref(args[0])} * {ref(args[1])}"
        elif op == "sum":
            expression = _sum_text([(c, ref(n)) for c, n in args[0]], args[1])
        elif trigonometry is not None:
            expression = trigonometry[target]
        else:
            expression = f"{op}({ref(args[0])})"
        if counts.get(target, 0) == 1:
            text[target] = f"({expression})"
        else:
            lines.append(f"{target} = {expression}")
    return lines, outputs


def render_python(program, name):
    """Source of ``name(q0, ...) -> tuple`` on floats."""
    lines, outputs = straight_line(program)
    body = "".join(f"    {line}\n" for line in lines)
    source = (f"def {name}({', '.join(program.inputs)}):\n{body}"
              f"    return ({', '.join(outputs)},)\n")
    return compile_kernel(source, name, {"cos": math.cos, "sin": math.sin})
