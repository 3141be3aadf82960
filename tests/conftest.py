import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).parent))

import pytest  # noqa: E402


@pytest.fixture(scope="session", autouse=True)
def _paper_kernels_in_memory():
    """Compile (or load from numba's cache) the paper model's Gear-5 kernels once per test process, first.

    Sweeps run on a process pool forked from the test process: forked after this, the pool's workers inherit
    the compiled kernels instead of each compiling them again (with an empty cache, as in CI, several
    compilations of the same kernel at once)."""
    from vibrobed import ContactParameters, Container, Simulation

    sim = Simulation([[5.0, 1.0]], contact=ContactParameters.from_restitution(0.9, 0.01), container=Container(26.0),
                     dt=2e-4)
    sim.advance(2)
