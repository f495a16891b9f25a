"""The numba backend: a program compiled to machine code, kept on disk.

Each program gets four compiled kernels:

* ``single(q, out)``: one configuration, a float array ``(k,)`` in, the
  outputs written into ``out (width,)``; False (nothing written) when ``q``
  has the wrong length or a value that is not finite, so that the caller
  can raise the library's message. (An array made by the caller and filled
  here costs half of one made and returned by compiled code.)
* ``single_tuple(q)``: the same, returning a tuple of floats (all NaN
  for bad input), for programs of at most ``TUPLE_MAX`` outputs;
* ``angles(Q, out)``: the arguments of the program's cosines and sines for a
  chunk of configurations;
* ``batch(Q, C, S, out)``: a chunk of configurations ``Q (c, k)``, with the
  cosines ``C`` and sines ``S`` of the program's trigonometric arguments
  ``(c, m)``, written into ``out (c, width)``.

The batch's trigonometry is computed between ``angles`` and ``batch``, on
whole chunks (``CompiledKernels.run_batch``), by ``numba_trig.cos_sin``: a
loop that LLVM vectorises for AVX2 and AVX-512 alike (2-3 ns an element for
both functions), where a compiled loop calling libm would cost more than
all the arithmetic, and numpy's own cosine and sine are SIMD only with
AVX-512 (14 ns an element without it). (The arguments of every cosine and
sine in a program are affine in the inputs: half joint angles plus
offsets.) Chunks run on all cores when there are many: the kernels release
the GIL.

The generated source is written to a file named by its SHA-256 in the cache
folder (``DQ_FK_CACHE_DIR``, else ``$XDG_CACHE_HOME/dq_fk`` or
``~/.cache/dq_fk``), and numba's ``cache=True`` keeps the machine code next
to it: a chain seen before loads in milliseconds, keyed by its source.
"""

import contextlib
import hashlib
import importlib.util
import os
import sys
import tempfile
import threading
from concurrent.futures import ThreadPoolExecutor

import numpy as np

from .program import operands
from .python_backend import straight_line

CACHE_ENV = "DQ_FK_CACHE_DIR"
BATCH_CHUNK = 4096
"""Configurations per compiled pass: the chunk's inputs, trigonometry and
outputs stay in the core's cache."""
PARALLEL_MIN = 4 * BATCH_CHUNK
"""Below this many configurations one thread is faster than starting more."""
TUPLE_MAX = 16
"""Outputs up to this many also get a kernel that returns a tuple of floats."""

_lock = threading.Lock()
_pools = {}


def cache_folder():
    folder = os.environ.get(CACHE_ENV)
    if not folder:
        base = os.environ.get("XDG_CACHE_HOME") or os.path.join(
            os.path.expanduser("~"), ".cache")
        folder = os.path.join(base, "dq_fk")
    return os.path.join(folder, "kernels")


def trigonometry(program):
    """``(arguments, replacements)`` of the program's cosines and sines.

    ``arguments`` is ``(A (m, k), b (m,))``: argument ``j`` is
    ``A[j] @ q + b[j]``; ``replacements`` maps each cos/sin statement's
    target to ``C[i, j]`` or ``S[i, j]``. None when an argument is not
    affine in the inputs.
    """
    index = {name: i for i, name in enumerate(program.inputs)}
    affine = {}   # variable -> (coefficients over inputs, constant)
    for name in program.inputs:
        row = np.zeros(len(program.inputs))
        row[index[name]] = 1.0
        affine[name] = (row, 0.0)
    rows, argument_of, replacements = [], {}, {}
    for target, op, args in program.live():
        if op == "sum" and all(name in affine for _, name in args[0]):
            row = np.zeros(len(program.inputs))
            for coefficient, name in args[0]:
                row = row + coefficient * affine[name][0]
            constant = args[1] + sum(c * affine[n][1] for c, n in args[0])
            affine[target] = (row, constant)
        elif op in ("cos", "sin"):
            argument = args[0]
            if argument not in affine:
                return None
            if argument not in argument_of:
                argument_of[argument] = len(rows)
                rows.append(affine[argument])
            column = argument_of[argument]
            replacements[target] = f"{'C' if op == 'cos' else 'S'}[i, {column}]"
    a = np.array([r for r, _ in rows]).reshape(len(rows), len(program.inputs))
    b = np.array([c for _, c in rows])
    return (a, b), replacements


def render_numba(program, name):
    """The program's compiled kernels, as a ``CompiledKernels``."""
    trig = trigonometry(program)
    if trig is None:   # compute the trigonometry in the compiled loop
        trig = (np.zeros((0, len(program.inputs))), np.zeros(0)), None
    source = _module_source(program, name, trig)
    module = load(source, name)
    return CompiledKernels(module.single, getattr(module, "single_tuple", None),
                           module.angles, module.batch, len(trig[0][1]),
                           program.outputs, source)


def single_source(program, name, decorator):
    """The source of ``single``, named ``name`` under ``decorator`` (a line)."""
    k, width = len(program.inputs), program.outputs
    unpack = "".join(f"    {v} = q[{j}]\n" for j, v in enumerate(program.inputs))
    lines, outputs = straight_line(program)
    finite = " + ".join(program.inputs) or "0.0"
    return (
        f"{decorator}\n"
        f"def {name}(q, out):\n"
        f"    if q.shape[0] != {k} or out.shape[0] != {width}:\n"
        f"        return False\n"
        f"{unpack}"
        f"    if not isfinite({finite}):\n"
        f"        return False\n"
        + "".join(f"    {line}\n" for line in lines)
        + "".join(f"    out[{j}] = {v}\n" for j, v in enumerate(outputs))
        + "    return True\n")


def _module_source(program, name, trig):
    k, width = len(program.inputs), program.outputs
    unpack = "".join(f"    {v} = q[{j}]\n" for j, v in enumerate(program.inputs))
    lines, outputs = straight_line(program)
    finite = " + ".join(program.inputs) or "0.0"
    single = single_source(program, "single", "@njit(boolean(IN_1D, float64[::1]), "
                                              "cache=True, nogil=True)")
    # The same as a tuple of floats, for calls that return floats: NaN first
    # for bad input (the caller then takes the checking path).
    nan = "(" + "nan, " * width + ")"
    single_tuple = (
        f"@njit(UniTuple(float64, {width})(IN_1D), cache=True, nogil=True)\n"
        f"def single_tuple(q):\n"
        f"    if q.shape[0] != {k}:\n"
        f"        return {nan}\n"
        f"{unpack}"
        f"    if not isfinite({finite}):\n"
        f"        return {nan}\n"
        + "".join(f"    {line}\n" for line in lines)
        + f"    return ({', '.join(outputs)},)\n") if width <= TUPLE_MAX else ""
    a, b = trig[0]
    terms = [" + ".join([f"{a[j, i]!r} * q[{i}]" for i in range(k) if a[j, i]]
                        + [repr(float(b[j]))]) for j in range(len(b))]
    angles = (
        "@njit(void(IN_2D, float64[:, ::1]), cache=True, nogil=True)\n"
        "def angles(Q, out):\n"
        "    for r in range(out.shape[0]):\n"
        "        q = Q[r]\n"
        + "".join(f"        out[r, {j}] = {t}\n" for j, t in enumerate(terms))
        + ("" if terms else "        pass\n"))
    lines, outputs = straight_line(program, trig[1])
    used = {name for _, op, args in program.live() for name in operands(op, args)}
    rows = "".join(f"        {v} = Q[i, {j}]\n" for j, v in enumerate(program.inputs)
                   if v in used)
    batch = (
        "@njit(void(IN_2D, float64[:, ::1], float64[:, ::1], "
        "float64[:, ::1]), cache=True, nogil=True)\n"
        "def batch(Q, C, S, out):\n"
        "    for i in range(out.shape[0]):\n"
        + rows
        + "".join(f"        {line}\n" for line in lines)
        + "".join(f"        out[i, {j}] = {v}\n" for j, v in enumerate(outputs)))
    return (f'"""dq_fk kernel {name}: generated, do not edit."""\n'
            f"import numpy as np\nfrom math import cos, sin, isfinite, nan\n"
            f"from numba import boolean, float64, njit, void\n"
            f"from numba.types import Array, UniTuple\n\n"
            f"# Inputs read-only, so that arrays a caller cannot write to are\n"
            f"# taken too (writable ones convert to these).\n"
            f"IN_1D = Array(float64, 1, 'C', readonly=True)\n"
            f"IN_2D = Array(float64, 2, 'C', readonly=True)\n\n\n"
            f"{single}\n\n{single_tuple}\n\n"
            f"{angles}\n\n{batch}")


def load(source, name):
    """The module of ``source``, from a file in the cache folder named by its hash.

    numba caches the machine code of a function defined in a file (next to
    it, in ``__pycache__``); where the cache folder cannot be written, a
    temporary folder serves this process alone.
    """
    digest = hashlib.sha256(source.encode()).hexdigest()[:32]
    module_name = f"dq_fk_kernel_{digest}"
    if module_name in sys.modules:
        return sys.modules[module_name]
    for folder in (cache_folder(), None):
        try:
            folder = folder or tempfile.mkdtemp(prefix="dq_fk_kernels_")
            os.makedirs(folder, exist_ok=True)
            path = os.path.join(folder, f"{module_name}.py")
            if not os.path.exists(path):
                with open(path + f".{os.getpid()}", "w", encoding="utf-8") as stream:
                    stream.write(source)
                os.replace(path + f".{os.getpid()}", path)
            break
        except OSError:
            continue
    with _lock:   # numba's compiler is not to be entered twice at once
        try:
            return _execute(module_name, path)
        except Exception:   # a cache entry of another numba, or damaged
            _forget_cache(path)
        try:
            return _execute(module_name, path)
        except Exception:   # no cache to be had here: compile for this process
            path = os.path.join(tempfile.mkdtemp(prefix="dq_fk_kernels_"),
                                f"{module_name}.py")
            with open(path, "w", encoding="utf-8") as stream:
                stream.write(source.replace("cache=True", "cache=False"))
            return _execute(module_name, path)


def _execute(module_name, path):
    spec = importlib.util.spec_from_file_location(module_name, path)
    module = importlib.util.module_from_spec(spec)
    # In sys.modules before it runs: numba names the module of the code it
    # caches, and finds it again there when it loads the cache.
    sys.modules[module_name] = module
    try:
        spec.loader.exec_module(module)
    except BaseException:
        del sys.modules[module_name]
        raise
    return module


def _forget_cache(path):
    folder, name = os.path.split(path)
    cache = os.path.join(folder, "__pycache__")
    stem = name[:-len(".py")]
    for entry in os.listdir(cache) if os.path.isdir(cache) else ():
        if entry.startswith(stem + "."):
            with contextlib.suppress(OSError):
                os.unlink(os.path.join(cache, entry))


class CompiledKernels:
    """A program's compiled single and batch kernels, and how to run the batch."""

    def __init__(self, single, single_tuple, angles, batch, trigonometric,
                 width, source):
        self.single = single
        self.single_tuple = single_tuple
        self._angles = angles
        self._batch = batch
        self._trigonometric = trigonometric
        self.width = width
        self.source = source

    def run_batch(self, values):
        """The outputs ``(N, width)`` of ``values (N, k)``."""
        values = np.ascontiguousarray(values, dtype=float)
        count = values.shape[0]
        out = np.empty((count, self.width))
        starts = list(range(0, count, BATCH_CHUNK))
        if count < PARALLEL_MIN:
            self._run_chunks(values, out, starts)
            return out
        workers = os.cpu_count() or 1
        shares = [starts[w::workers] for w in range(workers)]
        list(_executor().map(lambda s: self._run_chunks(values, out, s), shares))
        return out

    def _run_chunks(self, values, out, starts):
        from .numba_trig import cos_sin   # (numba only when it runs)
        m = self._trigonometric
        rows = min(BATCH_CHUNK, values.shape[0])
        angles = np.empty((rows, m))
        cosines = np.empty((rows, m))
        sines = np.empty((rows, m))
        for start in starts:
            stop = min(start + BATCH_CHUNK, values.shape[0])
            c = stop - start
            a, cos_c, sin_c = angles[:c], cosines[:c], sines[:c]
            self._angles(values[start:stop], a)
            cos_sin(a.reshape(-1), cos_c.reshape(-1), sin_c.reshape(-1))
            self._batch(values[start:stop], cos_c, sin_c, out[start:stop])


def in_parallel(work, count, minimum=PARALLEL_MIN, shares_per_core=1, pool="dq_fk_batch"):
    """``work(start, stop)`` over ``range(count)``: in one call below
    ``minimum``, else in ``shares_per_core`` shares per core, which this
    thread and one helper per other core from the pool named ``pool`` take
    as they come free (more of them even out work whose cost varies from
    item to item; ``work`` must release the GIL: a compiled ``nogil``
    kernel). The list of what ``work`` returned, share after share.

    Each helper takes shares until none is left: a hand-over to a pool
    thread and back (a wake-up of another core, dear in a VM) per core, not
    per share; a helper that has not started when the shares are done is
    cancelled, so that work that itself calls ``in_parallel`` on the same
    pool does not wait for itself (``CompiledKernels.run_batch`` waits for
    its pool's threads: work running FK batches needs a pool of its own)."""
    if count < minimum:
        return [work(0, count)]
    cores = os.cpu_count() or 1
    shares = min(count, cores * shares_per_core)
    bounds = [count * w // shares for w in range(shares + 1)]
    results = [None] * shares
    pending = iter(range(shares))   # (one iterator: each share taken once, under the GIL)

    def take():
        for w in pending:
            results[w] = work(bounds[w], bounds[w + 1])
    helpers = [_executor(pool).submit(take) for _ in range(min(cores, shares) - 1)]
    try:
        take()
    finally:
        failures = [h.exception() for h in helpers if not h.cancel()]
    for failure in failures:
        if failure is not None:
            raise failure
    return results


def _executor(name="dq_fk_batch"):
    with _lock:
        if name not in _pools:
            _pools[name] = ThreadPoolExecutor(max_workers=os.cpu_count() or 1,
                                              thread_name_prefix=name)
        return _pools[name]
