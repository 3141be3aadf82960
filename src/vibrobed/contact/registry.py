"""The contact laws vibrobed knows, by name (no compiled code: the config imports this).

Each law is one module of :mod:`vibrobed.contact` (its parameters and their (ε, t_c)
inversion, its compiled force law with the equation in the docstring, its wall variant
and the per-contact history it needs). The integer id is how the compiled kernels are
specialised: the id is a compile-time constant of each kernel, so the law's branch is
folded away and no runtime test on the law sits in the hot loop.
"""

LAWS = {"linear": 0, "hertz": 1, "walton_braun": 2}  # name (= module of vibrobed.contact) → kernel id
LAW_NAMES = tuple(LAWS)


def law_id(name: str) -> int:
    try:
        return LAWS[name]
    except KeyError:
        raise ValueError(f"unknown contact law {name!r} (known: {', '.join(LAW_NAMES)})") from None
