"""Property tests: any malformed config file or CLI value exits 2 with one line naming the
field — never a traceback, never partial output."""

import math
import string

import tomli_w
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from vibrobed.cli import FLAG_OF, main
from vibrobed.config import FIELDS

NUMERIC = [n for n, f in FIELDS.items() if f.type in ("int", "float")]
SETTINGS = settings(max_examples=150, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])

names = st.text(alphabet=string.ascii_lowercase + "_", min_size=1, max_size=12).filter(lambda s: s not in FIELDS)
junk_values = st.one_of(
    st.text(alphabet=string.ascii_letters + " !?", min_size=1, max_size=8).filter(lambda s: s.strip() and not s.strip().isdigit()),
    st.lists(st.integers(), max_size=3),
    st.dictionaries(st.sampled_from("abc"), st.integers(), max_size=2),
    st.booleans(),
)


def _below_range(name):
    m = FIELDS[name].metadata
    lo, hi = m["lo"], m["hi"]
    opts = []
    if lo is not None:
        opts.append(st.floats(min_value=-1e9, max_value=lo, exclude_max=not m["lo_open"]))
    if hi is not None:
        opts.append(st.floats(min_value=hi, max_value=max(1e9, 1e3 * hi), exclude_min=not m["hi_open"]))
    opts.append(st.sampled_from([math.nan, math.inf, -math.inf]))
    return st.one_of(opts)


bad_entry = st.one_of(
    st.tuples(names, st.integers()),  # unknown key
    st.tuples(st.sampled_from(NUMERIC), junk_values),  # wrong type
    st.sampled_from(NUMERIC).flatmap(lambda n: st.tuples(st.just(n), _below_range(n))),  # out of range, nan, inf
    st.tuples(st.sampled_from(["integrator", "flux_frame"]), st.text(max_size=6).filter(lambda s: s not in ("gear5", "verlet", "container", "lab"))),
    st.tuples(st.sampled_from(["clip_normal"]), st.integers()),
)


def _check(capsys, out, code, must_name):
    err = capsys.readouterr().err.strip()
    assert code == 2
    assert len(err.splitlines()) == 1, err
    assert "Traceback" not in err
    assert must_name in err
    assert not out.exists()


@SETTINGS
@given(entry=bad_entry, good=st.dictionaries(st.sampled_from(["seed", "periods"]), st.integers(1, 5), max_size=2))
def test_malformed_config_file(tmp_path, capsys, entry, good):
    key, value = entry
    good = {k: v for k, v in good.items() if k != key}
    if isinstance(value, float) and not math.isfinite(value):
        text = tomli_w.dumps(good) + f"{key} = {'nan' if math.isnan(value) else ('inf' if value > 0 else '-inf')}\n"
    else:
        text = tomli_w.dumps({**good, key: value})
    f = tmp_path / "c.toml"
    f.write_text(text)
    out = tmp_path / "out"
    _check(capsys, out, main(["run", "--config", str(f), "--out", str(out), "--quiet"]), key)


@SETTINGS
@given(data=st.binary(min_size=1, max_size=40))
def test_garbage_config_file(tmp_path, capsys, data):
    f = tmp_path / "c.toml"
    f.write_bytes(b"= " + data)  # never valid TOML
    out = tmp_path / "out"
    _check(capsys, out, main(["run", "--config", str(f), "--out", str(out), "--quiet"]), "config")


flag_fields = [n for n in FLAG_OF if n in NUMERIC]


@SETTINGS
@given(field=st.sampled_from(flag_fields), data=st.data())
def test_malformed_cli_value(tmp_path, capsys, field, data):
    value = data.draw(st.one_of(
        _below_range(field).map(repr),
        st.text(alphabet=string.ascii_letters, min_size=1, max_size=6).filter(lambda s: s.lower() not in ("nan", "inf", "infinity")),
    ))
    out = tmp_path / "out"
    _check(capsys, out, main(["run", FLAG_OF[field], value, "--out", str(out), "--quiet"]), FLAG_OF[field])
