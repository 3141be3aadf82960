"""Property tests: any malformed config file or CLI value exits 2 with one line naming the
field — never a traceback, never partial output."""

import math
import string

import tomli_w
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from vibrobed.cli.main import FLAG_OF, main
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
        st.text(alphabet=string.ascii_letters, min_size=1, max_size=6).filter(
            lambda s: s.lower() not in ("nan", "inf", "infinity") and not _valid(field, s)),
    ))
    out = tmp_path / "out"
    _check(capsys, out, main(["run", FLAG_OF[field], value, "--out", str(out), "--quiet"]), FLAG_OF[field])


def _valid(field, text):
    """Some letters are a valid quantity: pint reads ``--tc na`` as one nano-annum (3.16 cs), a legal t_c,
    and the run would start; such draws are not malformed."""
    from vibrobed.config import ConfigError, check_settings

    try:
        check_settings(**{field: text})
    except ConfigError:
        return False
    return True


# -- scales: alpha, amplitude, t_c (and dt_fraction, gravity, periods) over many orders of magnitude --
def _log_uniform(lo_exp, hi_exp):
    return st.floats(min_value=lo_exp, max_value=hi_exp).map(lambda e: 10.0**e)


def _scale(lo_exp=-300, hi_exp=300):
    # most of the range is refused; the narrow draws also reach the runs that are accepted
    return st.one_of(_log_uniform(lo_exp, hi_exp), _log_uniform(-4, 4))


scales = st.fixed_dictionaries(
    {"alpha": _scale(), "amplitude": _scale(), "contact_time": _scale()},
    optional={"dt_fraction": _scale(), "gravity": _scale(), "compaction_alpha": _scale(),
              "periods": st.integers(1, 10**15), "max_steps": st.sampled_from([10**10, 10**18])},
)


@SETTINGS
@given(values=scales)
def test_any_scale_is_refused_in_one_line_or_has_a_finite_budget(values):
    from vibrobed.config import ConfigError, RunConfig, step_budget, warnings_for
    from vibrobed.runner.protocol import Runner

    try:
        cfg = RunConfig(**values)
    except ConfigError as exc:
        msg = str(exc)
        head = msg.split(":", 1)[0]
        assert "\n" not in msg and all(name in FIELDS for name in head.split(", ")), msg
        return
    b = step_budget(cfg)
    assert all(math.isfinite(v) for v in b.values())
    assert b["steps_per_period"] >= 20 and 0 < b["preparation"] and b["total"] <= cfg.max_steps
    assert 0 < b["seconds"] < math.inf
    runner = Runner(cfg)  # what a run sets up before its first step
    assert runner.nper == b["steps_per_period"]
    assert 0 < runner.dt <= cfg.dt * (1 + 1e-9) and math.isfinite(runner.dt)
    assert all("\n" not in w for w in warnings_for(cfg))


class _Started(Exception):
    pass


@SETTINGS
@given(values=scales)
def test_any_scale_on_the_command_line_exits_2_in_one_line_or_starts(tmp_path, capsys, monkeypatch, values):
    from vibrobed.runner import protocol

    def started(config, **kw):
        raise _Started

    monkeypatch.setattr(protocol, "run", started)
    flags = {"alpha": "--alpha", "amplitude": "--amplitude", "contact_time": "--tc", "dt_fraction": "--dt-fraction",
             "periods": "--periods", "max_steps": "--max-steps"}
    argv = ["run", "--quiet", "--out", str(tmp_path / "out")]
    rest = {}
    for k, v in values.items():
        if k in flags:
            argv += [flags[k], repr(v)]
        else:
            rest[k] = v
    if rest:
        f = tmp_path / "c.toml"
        f.write_text(tomli_w.dumps(rest))
        argv += ["--config", str(f)]
    try:
        code = main(argv)
    except _Started:
        lines = capsys.readouterr().err.strip().splitlines()
        assert all(line.startswith("vibrobed: warning: ") for line in lines), lines
        return
    err = capsys.readouterr().err.strip()
    assert code == 2 and len(err.splitlines()) == 1 and "Traceback" not in err, err
    assert err.startswith("vibrobed: error: ")
    assert not (tmp_path / "out").exists()
