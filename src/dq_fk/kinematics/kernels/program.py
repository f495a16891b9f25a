"""A kernel's program: the dual quaternion product, multiplied out symbolically.

A model's pose is a product of dual-quaternion factors (eqs. 10-18), most of
them constant and full of zeros and ones. ``DualQuaternionState`` multiplies
the factors symbolically, once, into a ``Program`` of the operations that
remain: zero terms are dropped, constants are folded, and repeated products
and sums are computed once. A constant scale factor (the ``sqrt(1/2)`` of
``alpha = +-pi/2``) rides along as the coefficient of a symbolic value and is
multiplied in only where that value enters a sum or an output, where it
often merges with other constants. The backends (``python_backend``,
``numpy_backend``, ``numba_backend``) render a program as source.

Every link frame (``components``) is the dual quaternion product of eq. 6,
factor by factor. Where only the last frame is wanted (a chain's ``fk`` and
``pose``), the same product is read in fewer operations: its primary part,
the product of the rotation quaternions alone, grouped so that rotations
about one axis meet first (``orientation``); its translation, the tool's
origin moved by each factor ``r + eps 0.5 t r`` as ``v -> r v r* + t``,
from the tool back to the base, where each DH factor turns a point in a
plane or shifts it (``origin_position``); and the dual part from the two,
``D = 0.5 t P`` (eq. 19 read backwards). LIRL15's pose takes 128
statements so, and 201 through the full product.

A symbolic value is a ``float`` (a known constant) or a ``(k, name)`` pair
meaning ``k * name``, where ``name`` is a variable of the program.
"""

import math

# Coefficients within this relative distance of +-1 are taken as +-1 when a
# common factor is pulled out of a sum: cos(pi/4) and sin(pi/4) differ in
# the last bits, and treating them as equal costs about 1e-15.
_UNIT_RATIO_TOL = 1e-15
_STRUCTURAL_ZERO = 1e-15
_RATIO_RANGE = (2.0 ** -10, 2.0 ** 10)
_SCALE_RANGE = (2.0 ** -60, 2.0 ** 60)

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
        self._sums = {}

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
        # The magnitude most terms share rides along as the coefficient, so
        # that those terms enter the sum without a multiplication.
        magnitudes = [abs(k) for k, _ in syms]
        common = max(magnitudes, key=lambda m: sum(
            abs(n / m - 1.0) <= _UNIT_RATIO_TOL for n in magnitudes))
        ratios = [k / common for k, _ in syms]
        # The variable holds the sum divided by ``common``: a ``common`` or
        # ratios far from 1 would scale its values far from the terms' own
        # and could overflow (or lose the terms) where the sum does not.
        if _SCALE_RANGE[0] <= common <= _SCALE_RANGE[1] and \
                all(_RATIO_RANGE[0] <= abs(r) <= _RATIO_RANGE[1] for r in ratios) and \
                math.isfinite(const / common):
            ratios = [math.copysign(1.0, r) if abs(abs(r) - 1.0) <= _UNIT_RATIO_TOL
                      else r for r in ratios]
        else:
            common = 1.0
            ratios = [k for k, _ in syms]
        if 1.0 not in ratios and (-1.0 in ratios or all(r < 0 for r in ratios)):
            common, ratios = -common, [-r for r in ratios]
        # Positive terms first, a unit one leading: an expression never
        # starts with a negation or a multiplication it can avoid.
        order = sorted(range(len(syms)),
                       key=lambda i: (ratios[i] < 0, abs(ratios[i]) != 1.0))
        terms = [(ratios[i], syms[i][1]) for i in order]
        key = (tuple(terms), const / common)
        if key not in self._sums:
            self._sums[key] = self._emit("sum", (list(terms), const / common))
        return (common, self._sums[key])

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

    def rotation_matrix(self, r):
        """The rows of the rotation matrix of the unit quaternion ``r``."""
        if all(isinstance(x, float) for x in r):
            norm = math.sqrt(sum(x * x for x in r))
            r = [x / norm for x in r]
        w, x, y, z = r

        def twice(*pairs):
            return self.add([self.scale(self.multiply(a, b), 2.0 * sign)
                             for sign, a, b in pairs])

        def one_minus_twice(a, b):
            return self.add([1.0, self.scale(self.multiply(a, a), -2.0),
                             self.scale(self.multiply(b, b), -2.0)])

        rows = [
            [one_minus_twice(y, z), twice((1, x, y), (-1, w, z)),
             twice((1, x, z), (1, w, y))],
            [twice((1, x, y), (1, w, z)), one_minus_twice(x, z),
             twice((1, y, z), (-1, w, x))],
            [twice((1, x, z), (-1, w, y)), twice((1, y, z), (1, w, x)),
             one_minus_twice(x, y)],
        ]
        return [[_structural(e) for e in row] for row in rows]

    def rotated(self, r, v):
        """The vector ``v`` (3 values) rotated by the unit quaternion ``r``."""
        return [self.add([self.multiply(e, c) for e, c in zip(row, v)])
                for row in self.rotation_matrix(r)]

    def translation(self, p, d):
        """The three values of ``2 d p*`` (eq. 19) of a pose ``p + eps d``."""
        conj = [p[0]] + [self.scale(v, -1.0) for v in p[1:]]
        twice_d = [self.scale(v, 2.0) for v in d]
        return [self.add(t) for t in self.quat_product_terms(twice_d, conj)[1:]]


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
        # The factors in multiplication order, for ``origin_position``.
        self.factors = []
        self._record_constant(self.p, self.d)

    def copy(self):
        """An independent state at the same pose (a branch of a tree)."""
        state = DualQuaternionState(self.program, [0.0] * 8)
        state.p, state.d = list(self.p), list(self.d)
        state.pending = None if self.pending is None else list(self.pending)
        state.factors = list(self.factors)
        return state

    def rotate(self, r):
        """Right-multiply by the rotation quaternion ``r`` (4 values)."""
        self._flush()
        self.factors.append(("rotate", list(r)))
        self.p = self.program.quat_product(self.p, r)
        self.d = self.program.quat_product(self.d, r)

    def translate(self, t):
        """Right-multiply by the translation ``t`` (3 values, child frame)."""
        self.factors.append(("translate", list(t)))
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
        self._record_constant(r, e)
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
        return self.program.translation(self.p, self.d)

    def origin_position(self):
        """The position of eq. 19 as the pose's action on the origin of its
        last frame, the factors applied right to left.

        The same numbers as ``position``, in fewer operations when only the
        pose is wanted: each factor moves a point by an elementary rotation
        (a planar one for a DH screw, with ``cos theta = 1 - 2 sin^2(theta/2)``
        and ``sin theta = 2 sin(theta/2) cos(theta/2)`` from the half angles
        the quaternions already hold) or a shift, and the dual part, which
        only ``position`` reads, is left out of the program.
        """
        point = [0.0, 0.0, 0.0]
        for kind, value in reversed(self.factors):
            if kind == "translate":
                point = [self.program.add([t, v]) for t, v in zip(value, point)]
            else:
                point = self.program.rotated(value, point)
        return point

    def _record_constant(self, r, e):
        """Record the constant pose ``r + eps e`` as a shift then a rotation."""
        self.factors.append(("translate", self.program.translation(r, e)))
        self.factors.append(("rotate", r))

    def orientation(self):
        """The four values of ``P`` (eq. 20) from the rotations alone, for a
        program that reads nothing else of the state.

        The product is the same; the grouping differs: rotations about one
        axis with only translations between them are multiplied first, as
        their product keeps two numbers (``Rz(a) Rz(b) = Rz(a + b)``).
        """
        runs = []
        for kind, r in self.factors:
            if kind != "rotate" or r == [1.0, 0.0, 0.0, 0.0]:
                continue
            axis = _single_axis(r)
            if runs and axis is not None and _single_axis(runs[-1]) == axis:
                runs[-1] = self.program.quat_product(runs[-1], r)
            else:
                runs.append(r)
        p = [1.0, 0.0, 0.0, 0.0]
        for r in runs:
            p = self.program.quat_product(p, r)
        return p

    def pose_components(self):
        """The 8 components of the pose for a program that reads nothing
        else of the state: ``orientation`` and ``origin_position``, the dual
        part from them as eq. 19 read backwards, ``D = 0.5 t P``."""
        r = self.orientation()
        half = [0.0] + [self.program.scale(v, 0.5) for v in self.origin_position()]
        return r + self.program.quat_product(half, r)


def _single_axis(r):
    """The one vector component of the quaternion ``r`` that is not zero, or None."""
    axes = [i for i in (1, 2, 3) if r[i] != 0.0]
    return axes[0] if len(axes) == 1 else None


def _structural(value):
    """A constant matrix entry within rounding of zero as zero: cos(pi/2)
    is 6e-17 in floats, and keeping it would cost an operation per use for
    a term below the rounding of the others (entries are at most 1)."""
    if isinstance(value, float) and abs(value) < _STRUCTURAL_ZERO:
        return 0.0
    return value


def operands(op, args):
    """The variables a statement reads."""
    if op == "mul" or op in ("cos", "sin"):
        return list(args)
    if op == "sum":
        return [name for _, name in args[0]]
    value = args[1]
    return [] if isinstance(value, float) else [value[1]]
