"""The contact-law seam: a law is one module of ``vibrobed.contact.laws``; the registry finds it, and the
config, the command line and the kernels read what it declares (docs/contact-laws.md)."""

import dataclasses
import hashlib
import subprocess
import sys
import types
from pathlib import Path

import pytest

import vibrobed.contact.laws as laws_package
from vibrobed.cli.collide import LAW_FLAGS
from vibrobed.cli.main import RUN_FLAGS
from vibrobed.config import FIELDS
from vibrobed.contact import registry
from vibrobed.contact.law import Law, Parameter
from vibrobed.contact.model import ContactModel
from vibrobed.engines.soft.kernels import Params, make_kernels


def test_the_laws_are_the_files_of_the_laws_folder_the_papers_first(tmp_path):
    files = sorted(p.stem for p in Path(laws_package.__file__).parent.glob("*.py") if not p.stem.startswith("_"))
    assert sorted(registry.LAW_NAMES) == files
    assert registry.LAW_NAMES[0] == registry.DEFAULT == "linear"
    assert ContactModel().law == registry.DEFAULT and FIELDS["contact_law"].default == registry.DEFAULT
    # a folder with a new law in it: found by its file name, private modules and packages left out
    for name in ("zeta", "linear", "alpha", "_helpers"):
        (tmp_path / f"{name}.py").write_text("")
    (tmp_path / "pkg").mkdir()
    (tmp_path / "pkg" / "__init__.py").write_text("")
    assert registry.discover(tmp_path) == ("linear", "alpha", "zeta")


@pytest.mark.parametrize("name", registry.LAW_NAMES)
def test_every_law_declares_itself_completely(name):
    law = registry.law(name)
    assert law.name == name and law.module.__name__ == f"vibrobed.contact.laws.{name}"
    assert law.description and len(law.history) <= 1
    model_fields = {f.name for f in dataclasses.fields(ContactModel)}
    for p in law.parameters:  # a parameter is a config field and a ContactModel field of the same name
        assert p.field in FIELDS and p.field in model_fields and p.flag.startswith("--")
    c = ContactModel(law=name).constants()
    engine_fields = {"side_factor", "side_factor_t", "friction", "kt_ratio", "diam", "width", "skin", "cutoff", "floor",
                     "grav", "acc_amp", "omega", "dt"}
    assert set(c) <= set(Params._fields) - engine_fields  # the kernels' law fields, by name
    at = law.contacts(c, 20.0, 1.0)
    assert set(at) == {"pair", "bottom", "side_wall"}
    assert at["pair"][0] == pytest.approx(0.01, rel=1e-9) and at["pair"][1] == pytest.approx(0.9, rel=1e-9)


def test_config_and_command_line_read_the_registry():
    assert FIELDS["contact_law"].metadata["choices"] == registry.LAW_NAMES
    for flags in (RUN_FLAGS, LAW_FLAGS):
        flag, text = flags["contact_law"]
        assert flag == "--law" and all(name in text for name in registry.LAW_NAMES)
        for p in registry.parameters():
            assert flags[p.field] == (p.flag, p.meaning)
    assert {p.field for p in registry.parameters()} >= {"reference_velocity"}  # Hertz's v_ref


def test_history_and_special_cases_come_from_the_law():
    assert ContactModel(law="walton_braun").has_history and not ContactModel(law="hertz").has_history
    assert ContactModel(law="hertz", friction=0.5).has_history  # the Coulomb spring
    wb = registry.law("walton_braun")
    assert wb.history == ("largest_overlap",) and wb.plastic_overlap(0.9) == pytest.approx(1 - 0.81, rel=1e-15)
    assert registry.law("linear").plastic_overlap(0.9) == 0.0 and registry.law("linear").abrupt_end
    assert not registry.law("hertz").abrupt_end and not wb.abrupt_end
    assert "v_ref" in ContactModel(law="hertz").summary() and "v_ref" not in ContactModel().summary()


def _fake_law(**changes):
    m = types.ModuleType("vibrobed.contact.laws.fake")
    lin = registry.law("linear").module
    for attr in ("DESCRIPTION", "PARAMETERS", "HISTORY", "constants", "derived", "contacts", "pair_coefficients",
                 "wall_coefficients", "normal"):
        setattr(m, attr, getattr(lin, attr))
    for k, v in changes.items():
        if v is None:
            delattr(m, k)
        else:
            setattr(m, k, v)
    return m


def test_a_malformed_law_is_refused_naming_what_is_wrong():
    assert Law.of("fake", _fake_law()).abrupt_end is False  # the optional declarations have their defaults
    with pytest.raises(TypeError, match="does not declare normal"):
        Law.of("fake", _fake_law(normal=None))
    with pytest.raises(TypeError, match="must be compiled"):
        Law.of("fake", _fake_law(normal=lambda p, d, v, k, c, ct, h: (0.0, 0.0, 0.0, h)))
    with pytest.raises(TypeError, match="HISTORY"):
        Law.of("fake", _fake_law(HISTORY=("a", "b")))
    with pytest.raises(TypeError, match="PARAMETERS"):
        Law.of("fake", _fake_law(PARAMETERS=("reference_velocity",)))
    assert Law.of("fake", _fake_law(PARAMETERS=(Parameter("x", "--x", "x [mm]"),))).parameters[0].field == "x"
    with pytest.raises(ValueError, match="unknown contact law 'foo'"):
        registry.law("foo")


_CELLS = """
import hashlib, sys
from numba.core.serialize import dumps
from vibrobed.engines.soft.kernels import make_kernels
k = make_kernels(sys.argv[1], {friction}, {rotation}, False, True)
print(hashlib.sha256(dumps(tuple(c.cell_contents for c in k.gear5.py_func.__closure__))).hexdigest())
"""


def _cells_hash(kernels) -> str:
    from numba.core.serialize import dumps

    return hashlib.sha256(dumps(tuple(c.cell_contents for c in kernels.gear5.py_func.__closure__))).hexdigest()


def test_kernel_cache_keys_are_the_same_in_every_process():
    # numba keys a cached closure on its pickled cells: a cell holding a compiled function would pickle with a
    # fresh id in every process (a recompilation at every start); the law's module pickles by its name
    here = _cells_hash(make_kernels("hertz", True, True, False, True))
    there = subprocess.run([sys.executable, "-c", _CELLS.format(friction=True, rotation=True), "hertz"],
                           capture_output=True, text=True, check=True).stdout.strip()
    assert here == there
    keys = {_cells_hash(make_kernels(name, True, True, False, True)) for name in registry.LAW_NAMES}
    assert len(keys) == len(registry.LAW_NAMES)  # one cache entry per law
    assert make_kernels("hertz", True, True, False, True) is make_kernels(registry.law_id("hertz"), 1, 1, 0, 1)


def test_every_specialised_kernel_has_a_name_of_its_own():
    # numba names a compiled function by its qualified name and a per-process counter: two processes can give one
    # symbol to two specialisations of a closure, and a process that loads both from the cache runs one body for the
    # other (numba issue #10486; seen here: a friction run's Gear pass resolved to the paper model's). Each
    # specialisation is therefore named after its flags, so no two bodies share a symbol, whatever the counters.
    import itertools

    from vibrobed.engines.soft.kernels import integrators

    variants = [("linear", False, False, False, False, 0), ("linear", True, True, False, True, 3),
                ("linear", True, False, False, True, 3), ("linear", False, True, False, False, 3),
                ("linear", False, False, True, False, 0), ("hertz", True, True, False, True, 3),
                ("walton_braun", False, False, False, True, 0)]
    for kind in ("gear5", "verlet", "accelerations_at"):
        names = [getattr(make_kernels(*v), kind).py_func.__qualname__ for v in variants]
        assert len(set(names)) == len(variants), kind
    for make in (integrators._make_gear_pass, integrators._make_verlet_pass):
        flags = list(itertools.product((False, True), repeat=4))
        assert len({make(*f).py_func.__qualname__ for f in flags}) == len(flags)
