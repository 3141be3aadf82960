"""Contact laws: one module per law in :mod:`vibrobed.contact.laws`, found through :mod:`.registry`.

``vibrobed.contact.model.ContactModel`` combines a normal law (``linear``, the paper's, and
the others of :data:`.registry.LAW_NAMES`) with a tangential law (the paper's viscous one,
or Coulomb friction with a tangential spring), rotation and polydispersity, and derives
every constant the kernels need from (ε, t_c). What a law declares: :mod:`.law`.
Importing this package loads no compiled code; the law modules do (numba).
"""

from vibrobed.contact.registry import LAW_NAMES, law_id

__all__ = ["LAW_NAMES", "law_id"]
