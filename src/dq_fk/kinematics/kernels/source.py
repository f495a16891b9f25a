"""Generated source made into functions that tracebacks can show.

Each kernel gets a file name of its own, and its source goes into
``linecache``, so a traceback through a kernel (a NaN check, an interrupt)
prints the generated line instead of nothing.
"""

import itertools
import linecache

_SERIAL = itertools.count()


def compile_kernel(source, name, namespace):
    """The function ``name`` defined by ``source``, run in ``namespace``.

    The function's ``source`` attribute keeps the text.
    """
    filename = f"<dq_fk kernel {name} #{next(_SERIAL)}>"
    # (size, mtime, lines, name): an mtime of None keeps the entry through
    # linecache.checkcache, which drops entries whose file is missing.
    linecache.cache[filename] = (len(source), None,
                                 source.splitlines(keepends=True), filename)
    scope = dict(namespace)
    exec(compile(source, filename, "exec"), scope)
    function = scope[name]
    function.source = source
    return function
