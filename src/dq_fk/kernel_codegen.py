"""Straight-line forward-kinematics kernels generated per chain.

A chain's pose is a product of dual-quaternion factors (eqs. 10-18), most of
them constant and full of zeros and ones. This module multiplies the factors
symbolically once, when a chain first evaluates, and emits Python source that
does only the multiplications that remain: zero terms are dropped, constants
are folded, repeated products are computed once, and constant scale factors
(the ``sqrt(1/2)`` of ``alpha = +-pi/2``) ride along as coefficients and are
applied once at the end. The arithmetic is the dual quaternion product,
never a matrix.

The same program is rendered twice: on floats with ``math`` for one
configuration, and on numpy arrays for a chunk of configurations, where
every operation writes into a preallocated buffer (fresh temporaries would
make the allocator return and re-fault memory on every operation).

A symbolic value is a ``float`` (a known constant) or a ``(k, name)`` pair
meaning ``k * name``, where ``name`` is a variable of the program.
"""

import math

import numpy as np

# Coefficients within this relative distance of +-1 are taken as +-1 when a
# common factor is pulled out of a sum: cos(pi/4) and sin(pi/4) differ in
# the last bits, and treating them as equal costs about 1e-15.
_UNIT_RATIO_TOL = 1e-15

_HAMILTON = (  # per output component: (sign, index in p, index in q)
    ((1, 0, 0), (-1, 1, 1), (-1, 2, 2), (-1, 3, 3)),
    ((1, 0, 1), (1, 1, 0), (1, 2, 3), (-1, 3, 2)),
    ((1, 0, 2), (-1, 1, 3), (1, 2, 0), (1, 3, 1)),
    ((1, 0, 3), (1, 1, 2), (-1, 2, 1), (1, 3, 0)),
)


class Program:
    """Statements of one kernel, with constants folded as they are added.

    Statements are ``(target, op, args)``: ``("mul", (a, b))``,
    ``("sum", (terms, const))`` with ``terms`` a list of ``(coef, name)``,
    ``("cos", (a,))``, ``("sin", (a,))``; and ``(None, "out", (j, value))``
    for output number ``j``.
    """

    def __init__(self, inputs):
        self.inputs = list(inputs)
        self.statements = []
        self.outputs = 0
        self._count = 0
        self._products = {}

    def _emit(self, op, args):
        name = f"t{self._count}"
        self._count += 1
        self.statements.append((name, op, args))
        return name

    @staticmethod
    def scale(value, factor):
        if isinstance(value, float):
            return value * factor
        return (value[0] * factor, value[1])

    def multiply(self, a, b):
        if isinstance(a, float) or isinstance(b, float):
            if isinstance(a, float) and isinstance(b, float):
                return a * b
            const, sym = (a, b) if isinstance(a, float) else (b, a)
            return 0.0 if const == 0.0 else self.scale(sym, const)
        key = tuple(sorted((a[1], b[1])))
        if key not in self._products:
            self._products[key] = self._emit("mul", key)
        return (a[0] * b[0], self._products[key])

    def function(self, op, value):
        """``cos`` or ``sin`` of a symbolic value."""
        return (1.0, self._emit(op, (self.materialize(value),)))

    def materialize(self, value):
        """The name of a variable that holds ``value`` exactly."""
        if not isinstance(value, float) and value[0] == 1.0:
            return value[1]
        return self._emit("sum", ([(value[0], value[1])], 0.0)
                          if not isinstance(value, float) else ([], value))

    def add(self, terms):
        """The sum of symbolic values, as one statement at most."""
        const = float(sum(t for t in terms if isinstance(t, float)))
        syms = [t for t in terms if not isinstance(t, float) and t[0] != 0.0]
        if not syms:
            return const
        if len(syms) == 1 and const == 0.0:
            return syms[0]
        common = abs(syms[0][0])
        ratios = [k / common for k, _ in syms]
        if all(abs(abs(r) - 1.0) <= _UNIT_RATIO_TOL for r in ratios) and \
                math.isfinite(const / common):
            ratios = [math.copysign(1.0, r) for r in ratios]
        else:
            common = 1.0
            ratios = [k for k, _ in syms]
        if all(r < 0 for r in ratios):
            common, ratios = -common, [-r for r in ratios]
        # Positive terms first: an expression never starts with a negation.
        order = sorted(range(len(syms)), key=lambda i: ratios[i] < 0)
        terms = [(ratios[i], syms[i][1]) for i in order]
        return (common, self._emit("sum", (terms, const / common)))

    def output(self, value):
        self.statements.append((None, "out", (self.outputs, value)))
        self.outputs += 1

    def quat_product_terms(self, p, q):
        """Per component of ``p q``, the list of its product terms."""
        return [[self.scale(self.multiply(p[i], q[j]), float(sign))
                 for sign, i, j in component] for component in _HAMILTON]

    def quat_product(self, p, q):
        return [self.add(terms) for terms in self.quat_product_terms(p, q)]


class DualQuaternionState:
    """A symbolic pose ``P + eps D`` that factors multiply on the right."""

    def __init__(self, program, dq):
        self.g = program
        self.p = [float(v) for v in dq[:4]]
        self.d = [float(v) for v in dq[4:]]

    def copy(self):
        """An independent state at the same pose (a branch of a tree)."""
        state = DualQuaternionState(self.g, [0.0] * 8)
        state.p, state.d = list(self.p), list(self.d)
        return state

    def rotate(self, r):
        """Right-multiply by the rotation quaternion ``r`` (4 values)."""
        self.p = self.g.quat_product(self.p, r)
        self.d = self.g.quat_product(self.d, r)

    def translate(self, t):
        """Right-multiply by the translation ``t`` (3 values, child frame)."""
        half = [0.0] + [self.g.scale(v, 0.5) for v in t]
        extra = self.g.quat_product_terms(self.p, half)
        self.d = [self.g.add([d] + terms) for d, terms in zip(self.d, extra)]

    def transform(self, dq):
        """Right-multiply by a constant dual quaternion (8 floats)."""
        r = [float(v) for v in dq[:4]]
        e = [float(v) for v in dq[4:]]
        from_d = self.g.quat_product_terms(self.d, r)
        from_p = self.g.quat_product_terms(self.p, e)
        self.p = self.g.quat_product(self.p, r)
        self.d = [self.g.add(a + b) for a, b in zip(from_d, from_p)]

    def components(self):
        return self.p + self.d

    def position(self):
        """The three values of ``2 D P*`` (eq. 19)."""
        conj = [self.p[0]] + [self.g.scale(v, -1.0) for v in self.p[1:]]
        twice_d = [self.g.scale(v, 2.0) for v in self.d]
        return [self.g.add(t) for t in
                self.g.quat_product_terms(twice_d, conj)[1:]]


def _use_counts(statements):
    counts = {}
    for target, op, args in statements:
        for name in _operands(op, args):
            counts[name] = counts.get(name, 0) + 1
    return counts


def _operands(op, args):
    if op == "mul" or op in ("cos", "sin"):
        return list(args)
    if op == "sum":
        return [name for _, name in args[0]]
    value = args[1]
    return [] if isinstance(value, float) else [value[1]]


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


def render_scalar(program, name):
    """Source of ``name(q0, ...) -> tuple`` on floats.

    A variable used once is written into its single use, in parentheses,
    so the arithmetic is the same as the array rendering's.
    """
    counts = _use_counts(program.statements)
    text = {}
    lines, outputs = [], []

    def ref(var):
        return text.pop(var, var)

    for target, op, args in program.statements:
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
        else:
            expression = f"{op}({ref(args[0])})"
        if counts.get(target, 0) == 1:
            text[target] = f"({expression})"
        else:
            lines.append(f"{target} = {expression}")
    body = "".join(f"    {line}\n" for line in lines)
    source = (f"def {name}({', '.join(program.inputs)}):\n{body}"
              f"    return ({', '.join(outputs)},)\n")
    return _compile(source, name, {"cos": math.cos, "sin": math.sin})


def render_numpy(program, name):
    """Source of ``name(q0, ..., out, buffers)`` on arrays of one length.

    ``out`` is ``(m, outputs)``; ``buffers`` holds ``buffer_count`` arrays of
    length ``m``, reused once a value is dead. Returns the function, whose
    ``buffer_count`` attribute says how many buffers it needs.
    """
    last_use = {}
    for index, (target, op, args) in enumerate(program.statements):
        for var in _operands(op, args):
            last_use[var] = index
    free, where, lines = [], {}, []
    buffers = 0
    scratch = "s"

    def loc(var):
        return where.get(var, var)

    def release(op, args, index):
        for var in _operands(op, args):
            if last_use[var] == index and var in where:
                free.append(where.pop(var))

    for index, (target, op, args) in enumerate(program.statements):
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
        operands = {var: loc(var) for var in _operands(op, args)}
        if single_call:
            release(op, args, index)
        if free:
            buffer = free.pop()
        else:
            buffer = f"b{buffers}"
            buffers += 1
        lines.extend(_numpy_statement(op, args, buffer, scratch,
                                      operands.__getitem__))
        if not single_call:
            release(op, args, index)
        where[target] = buffer
    unpack = (f"    {', '.join(f'b{i}' for i in range(buffers))}, s = buffers\n"
              if buffers else "    s = buffers[0]\n")
    body = "".join(f"    {line}\n" for line in lines)
    arguments = ", ".join(program.inputs + ["out", "buffers"])
    source = (f"def {name}({arguments}):\n"
              f"{unpack}{body}")
    function = _compile(source, name, {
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


def render(program, name, backend):
    """``render_scalar`` or ``render_numpy`` by name: "scalar" or "numpy"."""
    return (render_scalar if backend == "scalar" else render_numpy)(program, name)


def _compile(source, name, namespace):
    scope = dict(namespace)
    exec(compile(source, f"<dq_fk kernel {name}>", "exec"), scope)
    function = scope[name]
    function.source = source
    return function


BATCH_CHUNK = 8192
"""Configurations per numpy pass: large enough that numpy's per-call cost is
small, small enough that the working set stays in cache."""


def run_batch(kernel, values, width):
    """``kernel`` (a ``render_numpy`` function) over rows of ``values`` ``(N, k)``.

    Returns ``(N, width)``.
    """
    count = values.shape[0]
    out = np.empty((count, width))
    columns = np.ascontiguousarray(values.T)
    chunk = max(1, min(BATCH_CHUNK, count))
    buffers = [np.empty(chunk) for _ in range(kernel.buffer_count)]
    for start in range(0, count, chunk):
        stop = min(start + chunk, count)
        if stop - start != chunk:
            buffers = [b[:stop - start] for b in buffers]
        kernel(*columns[:, start:stop], out[start:stop], buffers)
    return out
