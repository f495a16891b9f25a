"""A kernel's program: the dual quaternion product, multiplied out symbolically.

A model's pose is a product of dual-quaternion factors (eqs. 10-18), most of
them constant and full of zeros and ones. ``DualQuaternionState`` multiplies
the factors symbolically, once, into a ``Program`` of the operations that
remain: zero terms are dropped, constants are folded, and repeated products
are computed once. A constant scale factor (the ``sqrt(1/2)`` of
``alpha = +-pi/2``) rides along as the coefficient of a symbolic value and is
multiplied in only where that value enters a sum or an output, where it
often merges with other constants. The arithmetic is the dual quaternion
product, never a matrix. The backends (``python_backend``,
``numpy_backend``) render a program as source.

A symbolic value is a ``float`` (a known constant) or a ``(k, name)`` pair
meaning ``k * name``, where ``name`` is a variable of the program.
"""

import math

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
        if isinstance(value, float) or factor == 0.0:
            return float(value * factor) if isinstance(value, float) else 0.0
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

    def live(self):
        """The statements that an output depends on, in order (a product
        whose every use was dropped as zero computes nothing)."""
        needed, kept = set(), []
        for target, op, args in reversed(self.statements):
            if op == "out" or target in needed:
                kept.append((target, op, args))
                needed.update(operands(op, args))
        return kept[::-1]

    def quat_product_terms(self, p, q):
        """Per component of ``p q``, the list of its product terms."""
        return [[self.scale(self.multiply(p[i], q[j]), float(sign))
                 for sign, i, j in component] for component in _HAMILTON]

    def quat_product(self, p, q):
        return [self.add(terms) for terms in self.quat_product_terms(p, q)]


class DualQuaternionState:
    """A symbolic pose ``P + eps D`` that factors multiply on the right.

    Translations wait in ``pending`` until the next rotation or read-out, so
    that ``Tz(d) Tx(a)`` costs one translation, not two.
    """

    def __init__(self, program, dq):
        self.program = program
        self.p = [float(v) for v in dq[:4]]
        self.d = [float(v) for v in dq[4:]]
        self.pending = None

    def copy(self):
        """An independent state at the same pose (a branch of a tree)."""
        state = DualQuaternionState(self.program, [0.0] * 8)
        state.p, state.d = list(self.p), list(self.d)
        state.pending = None if self.pending is None else list(self.pending)
        return state

    def rotate(self, r):
        """Right-multiply by the rotation quaternion ``r`` (4 values)."""
        self._flush()
        self.p = self.program.quat_product(self.p, r)
        self.d = self.program.quat_product(self.d, r)

    def translate(self, t):
        """Right-multiply by the translation ``t`` (3 values, child frame)."""
        if self.pending is None:
            self.pending = list(t)
        else:
            self.pending = [self.program.add([a, b])
                            for a, b in zip(self.pending, t)]

    def _flush(self):
        if self.pending is None:
            return
        half = [0.0] + [self.program.scale(v, 0.5) for v in self.pending]
        self.pending = None
        extra = self.program.quat_product_terms(self.p, half)
        self.d = [self.program.add([d] + terms)
                  for d, terms in zip(self.d, extra)]

    def transform(self, dq):
        """Right-multiply by a constant dual quaternion (8 floats)."""
        self._flush()
        r = [float(v) for v in dq[:4]]
        e = [float(v) for v in dq[4:]]
        from_d = self.program.quat_product_terms(self.d, r)
        from_p = self.program.quat_product_terms(self.p, e)
        self.p = self.program.quat_product(self.p, r)
        self.d = [self.program.add(a + b) for a, b in zip(from_d, from_p)]

    def components(self):
        self._flush()
        return self.p + self.d

    def position(self):
        """The three values of ``2 D P*`` (eq. 19)."""
        self._flush()
        conj = [self.p[0]] + [self.program.scale(v, -1.0) for v in self.p[1:]]
        twice_d = [self.program.scale(v, 2.0) for v in self.d]
        return [self.program.add(t) for t in
                self.program.quat_product_terms(twice_d, conj)[1:]]

    def rotation(self):
        """The four values of ``P`` (eq. 20)."""
        self._flush()
        return list(self.p)




def operands(op, args):
    """The variables a statement reads."""
    if op == "mul" or op in ("cos", "sin"):
        return list(args)
    if op == "sum":
        return [name for _, name in args[0]]
    value = args[1]
    return [] if isinstance(value, float) else [value[1]]
