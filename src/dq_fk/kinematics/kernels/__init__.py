"""Straight-line kernels generated per model, and the backends that run them.

``program`` multiplies a model's dual-quaternion factors symbolically into a
``Program``; ``python_backend`` renders it as code on floats (one
configuration), ``numpy_backend`` as code on arrays (a batch),
``numba_backend`` as compiled code (both, kept on disk); ``source``
compiles the text so tracebacks show it; ``kernel_set`` keeps a model's
kernels.

Imports: ``dq_fk.algebra`` and numpy at most; the models of
``dq_fk.kinematics`` use these modules, not the other way round. A new
backend is a module here with a ``render_<name>(program, name)`` function,
listed in ``kernel_set._RENDER``.
"""
