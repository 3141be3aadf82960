"""vibrobed's benchmarks, validations and studies (not part of the installed package).

Run the scripts from the repository root as modules, e.g. ``python -m benchmarks.speed.bench``;
see ``benchmarks/README.md``. Shared helpers: :mod:`benchmarks.paper_bed` (the paper's bed in
the soft engine) and :mod:`benchmarks.protocol_runs` (whole runs of the protocol).
"""
