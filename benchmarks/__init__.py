"""Speed benchmarks: ``python -m benchmarks [--json PATH] [--only PREFIX] [--quick] [--list]``.

Each module here registers functions with ``@benchmark(group)`` (:mod:`benchmarks.registry`)
returning flat ``{key: float}`` figures, and is named in :data:`benchmarks.registry.MODULES`;
``__main__`` imports them, runs them, prints a table and writes one flat JSON dict. Timing
helpers are :mod:`benchmarks.measure`. :mod:`benchmarks.sim` is the simulator's.
"""
