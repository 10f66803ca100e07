"""Units in records (issue 25 item 5) and the records parts of item 9: each was a silent
wrong answer or an unreadable file on main before this change.

The sizes of the units are written here as literals from their definitions (1 in =
0.0254 m, 1 ft = 0.3048 m, g = 9.80665 m/s^2, 1 Gal = 1 cm/s^2), not read from the code.
"""

import importlib
import inspect
import re
import warnings

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st
from numpydoc.validate import validate

import specdyn as sd
from specdyn import cli, io, records, units

T = np.arange(300) * 0.01
AG = np.sin(7 * T) + 0.3 * np.cos(23 * T)

#: Header spellings and their size in m/s^2, by definition.
SPELLINGS = {
    "g": 9.80665,
    "G": 9.80665,
    "m/s^2": 1.0,
    "m/s2": 1.0,
    "M/SEC/SEC": 1.0,
    "cm/s^2": 0.01,
    "cm/s2": 0.01,
    "gal": 0.01,
    "Gal": 0.01,
    "mm/s^2": 0.001,
    "in/s^2": 0.0254,
    "ft/s^2": 0.3048,
    "ft/sec**2": 0.3048,
}


def write(path, header, times=T, values=AG, title=None):
    lines = ([title] if title else []) + [header]
    lines += [f"{float(t)!r},{float(a)!r}" for t, a in zip(times, values)]
    path.write_text("\n".join(lines) + "\n")
    return path


def model(tmp_path, record, extra_load="", units_table=""):
    text = (
        "[system]\nmass = 1.0\nstiffness = 400.0\ndamping = { rayleigh = [0.0, 0.002] }\n"
        f'[load]\nground = "{record}"\n{extra_load}\n[output]\nfile = "out.csv"\n'
        + (f"[units]\n{units_table}\n" if units_table else "")
    )
    (tmp_path / "m.toml").write_text(text)
    return tmp_path / "m.toml"


@pytest.mark.parametrize("spelling", list(SPELLINGS))
@pytest.mark.parametrize("cell", ["accel [{}]", "a ({})", "acc [ {} ]"])
def test_a_column_unit_in_the_header_is_converted(tmp_path, spelling, cell):
    # on main, 'accel [g]' was read as m/s^2: 9.81 times too small, without a word
    write(tmp_path / "r.csv", "t [s]," + cell.format(spelling))
    read = io.read_model(model(tmp_path, "r.csv"))
    np.testing.assert_allclose(read.ground[0], AG * SPELLINGS[spelling], rtol=1e-15)
    record = records.read_record(tmp_path / "r.csv")
    np.testing.assert_allclose(record.ag, AG * SPELLINGS[spelling], rtol=1e-15)


def test_white_space_separated_headers_keep_their_units(tmp_path):
    text = "time [s]   acc [cm/s^2]\n" + "".join(
        f"{t!r}   {a!r}\n" for t, a in zip(T.tolist(), AG.tolist())
    )
    (tmp_path / "w.txt").write_text(text)
    np.testing.assert_allclose(records.read_record(tmp_path / "w.txt").ag, AG * 0.01, rtol=1e-15)


def test_the_model_length_converts_a_header_unit(tmp_path):
    write(tmp_path / "r.csv", "t,ag [m/s^2]")
    cm = io.read_model(model(tmp_path, "r.csv", units_table='length = "cm"'))
    np.testing.assert_allclose(cm.ground[0], 100 * AG, rtol=1e-15)
    write(tmp_path / "g.csv", "t,ag [g]")
    ft = io.read_model(model(tmp_path, "g.csv", units_table='length = "ft"'))
    np.testing.assert_allclose(ft.ground[0], AG * 9.80665 / 0.3048, rtol=1e-15)


def test_units_acceleration_in_a_model_converts_a_column_without_a_unit(tmp_path):
    write(tmp_path / "r.csv", "t,ag")
    plain = io.read_model(model(tmp_path, "r.csv"))
    np.testing.assert_array_equal(plain.ground[0], AG)  # no unit anywhere: as written
    in_g = io.read_model(model(tmp_path, "r.csv", units_table='acceleration = "g"'))
    np.testing.assert_allclose(in_g.ground[0], 9.80665 * AG, rtol=1e-15)
    # and the response is that of the converted record, not of the numbers as written
    a = sd.solve(plain.system, plain.t, 9.80665 * plain.force, interpolation="foh")
    b = sd.solve(in_g.system, in_g.t, in_g.force, interpolation="foh")
    np.testing.assert_allclose(b.u, a.u, rtol=1e-13, atol=1e-15)
    write(tmp_path / "m.csv", "t,ag [m/s^2]")
    with pytest.raises(io.InputError, match=r"gives the unit 'm/s\^2' but \[units\] acceleration"):
        io.read_model(model(tmp_path, "m.csv", units_table='acceleration = "g"'))


def test_a_time_column_in_milliseconds_is_converted(tmp_path):
    write(tmp_path / "r.csv", "t [ms],ag [g]", times=1000 * T)
    read = io.read_model(model(tmp_path, "r.csv"))
    np.testing.assert_allclose(read.t, T, rtol=1e-13, atol=1e-15)
    t, _ = io.read_record(tmp_path / "r.csv", "m.toml: [load] ground")
    np.testing.assert_allclose(t, T, rtol=1e-13, atol=1e-15)


@pytest.mark.parametrize(
    "header, message",
    [
        ("t,ag [furlong/s^2]", r"unknown acceleration unit 'furlong/s\^2'; known: m/s\^2, cm/s\^2"),
        ("t,ag [m/s]", r"unknown acceleration unit 'm/s'"),
        ("t [min],ag", r"time column 't': unknown time unit 'min'; known: s, ms"),
    ],
)
def test_an_unknown_unit_is_an_error_naming_it(tmp_path, header, message):
    write(tmp_path / "r.csv", header)
    with pytest.raises(io.InputError, match=message):
        io.read_model(model(tmp_path, "r.csv"))
    with pytest.raises(records.RecordError, match=message):
        records.read_record(tmp_path / "r.csv")


def test_bad_units_tables_are_named(tmp_path):
    write(tmp_path / "r.csv", "t,ag")
    for table, message in [
        ('length = "furlong"', r"\[units\] length 'furlong' is not one of m, cm"),
        ('acceleration = "m/s"', r"\[units\] acceleration 'm/s' is not one of"),
        ('time = "ms"', r"\[units\] time 'ms' is not one of s .*'t \[ms\]'"),
    ]:
        with pytest.raises(io.InputError, match=r"m\.toml: " + message):
            io.read_model(model(tmp_path, "r.csv", units_table=table))


def at2_text(unit_line, values, dt=0.01):
    body = "\n".join(
        " ".join(f"{v:.8E}" for v in values[i : i + 5]) for i in range(0, len(values), 5)
    )
    return f"PEER\nEvent, station\n{unit_line}\nNPTS= {len(values)}, DT= {dt} SEC\n{body}\n"


@pytest.mark.parametrize(
    "unit_line, size",
    [
        ("ACCELERATION TIME SERIES IN UNITS OF G", 9.80665),
        ("ACCELERATION TIME SERIES IN UNITS OF CM/SEC/SEC", 0.01),
        ("ACCELERATION TIME SERIES IN UNITS OF CM/S^2", 0.01),
        ("ACCELERATION IN G", 9.80665),
        ("ACCELERATION TIME HISTORY IN UNITS OF (GAL).", 0.01),
    ],
)
def test_at2_headers_give_their_unit(tmp_path, unit_line, size):
    values = [0.1, -0.2, 0.3, 0.05, 0.0, -0.15]
    (tmp_path / "r.AT2").write_text(at2_text(unit_line, values))
    _, ag, _ = records.read_at2(tmp_path / "r.AT2")
    np.testing.assert_allclose(ag, np.array(values) * size, rtol=1e-15)
    _, ag_cm, _ = records.read_at2(tmp_path / "r.AT2", "cm")
    np.testing.assert_allclose(ag_cm, np.array(values) * size * 100, rtol=1e-15)


def test_at2_with_an_unknown_unit_is_refused(tmp_path):
    (tmp_path / "r.AT2").write_text(at2_text("ACCELERATION IN UNITS OF FURLONGS", [1.0, 2.0]))
    with pytest.raises(records.RecordError, match=r"line 3: unknown acceleration unit 'FURLONGS'"):
        records.read_at2(tmp_path / "r.AT2")


def test_a_scale_of_g_on_a_column_in_g_is_refused(tmp_path):
    write(tmp_path / "r.csv", "t,ag [g]")
    with pytest.raises(io.InputError, match=r"scale = 9.80665 would apply g twice"):
        io.read_model(model(tmp_path, "r.csv", "scale = 9.80665"))
    half = io.read_model(model(tmp_path, "r.csv", "scale = 0.5"))  # a real scale is kept
    np.testing.assert_allclose(half.ground[0], 0.5 * 9.80665 * AG, rtol=1e-15)


def test_specdyn_spectrum_writes_sa_and_psa_in_g(tmp_path, capsys, monkeypatch):
    monkeypatch.chdir(tmp_path)
    write(tmp_path / "r.csv", "t,ag [cm/s^2]", values=100 * AG)  # the record in cm/s^2
    code = cli.main(["spectrum", "r.csv", "--periods", "0.1,0.5,1", "--units", "g"])
    out = capsys.readouterr().out
    assert code == 0
    header = (tmp_path / "spectrum.csv").read_text().splitlines()[0]
    assert header == "period [s],damping,sd [m],sv [m/s],sa [g],psv [m/s],psa [g]"
    table = np.loadtxt(tmp_path / "spectrum.csv", delimiter=",", skiprows=1)
    expected = sd.response_spectrum(T, AG, [0.1, 0.5, 1.0], 0.05)  # AG in m/s^2
    np.testing.assert_allclose(table[:, 2], expected.sd, rtol=1e-12)
    np.testing.assert_allclose(table[:, 4], expected.sa / 9.80665, rtol=1e-12)
    np.testing.assert_allclose(table[:, 6], expected.psa / 9.80665, rtol=1e-12)
    lines = [line for line in out.splitlines() if line.startswith("units:")]
    assert (
        len(lines) == 1 and "values in cm/s^2 (its column header), converted to m/s^2" in lines[0]
    )
    assert "sa and psa [g]" in lines[0]
    assert cli.main(["spectrum", "r.csv", "--units", "furlong"]) == 2
    assert "--units: unknown acceleration unit 'furlong'" in capsys.readouterr().err


def test_solve_and_info_say_the_unit_used_in_one_line(tmp_path, capsys):
    write(tmp_path / "r.csv", "t,accel [g]")
    path = model(tmp_path, "r.csv", 'column = "accel"')
    assert cli.main(["solve", str(path), "--no-plot"]) == 0
    out = capsys.readouterr().out
    said = [line for line in out.splitlines() if line.startswith("units:")]
    assert said == [
        "units: ground record r.csv: column 'accel' in g (the header) converted to m/s^2 "
        "(g = 9.80665 m/s^2)"
    ]
    assert cli.main(["info", str(path)]) == 0
    assert said[0] in capsys.readouterr().out.splitlines()
    write(tmp_path / "plain.csv", "t,ag")
    assert cli.main(["info", str(model(tmp_path, "plain.csv"))]) == 0
    info = capsys.readouterr().out
    assert "column 'ag' has no unit: read as m/s^2" in info


def test_a_header_only_csv_is_one_clear_line(tmp_path, capsys, monkeypatch):
    # on main: numpy's UserWarning "input contained no data" leaked (3 lines on stderr)
    (tmp_path / "h.csv").write_text("t,ag [g]\n")
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        with pytest.raises(io.InputError, match=r"needs at least 2 rows of data under the header"):
            io.read_record(tmp_path / "h.csv", "m.toml: [load] ground")
    monkeypatch.chdir(tmp_path)
    for args in (["spectrum", "h.csv"], ["record", "h.csv", "--measures"]):
        assert cli.main(args) == 2
        captured = capsys.readouterr()
        assert captured.err.count("\n") == 1 and "Warning" not in captured.err, captured.err
        assert "needs at least 2 rows of data" in captured.err and captured.out == ""


def test_a_title_line_above_the_header_is_skipped_with_skip_rows(tmp_path, capsys):
    write(tmp_path / "r.csv", "t [s],ag [g]", title="El Centro 1940, station 117, N-S")
    with pytest.raises(
        io.InputError, match=r"line 1: 'El Centro 1940.*skip it with \[load\] skip_rows"
    ):
        io.read_model(model(tmp_path, "r.csv"))
    read = io.read_model(model(tmp_path, "r.csv", "skip_rows = 1"))
    np.testing.assert_allclose(read.ground[0], 9.80665 * AG, rtol=1e-15)
    t, columns = io.read_record(tmp_path / "r.csv", "x", skip_rows=1)  # the reader's argument
    np.testing.assert_allclose(columns["ag"], AG, rtol=1e-15)
    np.testing.assert_allclose(t, T, atol=1e-12)
    record = records.read_record(tmp_path / "r.csv", skip_rows=1)
    np.testing.assert_allclose(record.ag, 9.80665 * AG, rtol=1e-15)
    for bad in ("-1", "true", "1.5"):
        with pytest.raises(io.InputError, match=r"\[load\] skip_rows must be a whole number"):
            io.read_model(model(tmp_path, "r.csv", f"skip_rows = {bad}"))
    assert cli.main(["record", str(tmp_path / "r.csv"), "--measures"]) == 2
    assert "--skip-rows" in capsys.readouterr().err


def test_a_values_only_file_names_the_key_that_gives_dt(tmp_path, capsys, monkeypatch):
    (tmp_path / "v.csv").write_text("ag\n" + "".join(f"{a!r}\n" for a in AG.tolist()))
    with pytest.raises(io.InputError, match=r"give \[load\] dt = <step in s> in the model file"):
        io.read_model(model(tmp_path, "v.csv"))
    read = io.read_model(model(tmp_path, "v.csv", "dt = 0.01"))
    np.testing.assert_allclose(read.t, T, atol=1e-12)
    monkeypatch.chdir(tmp_path)
    assert cli.main(["record", "v.csv", "--measures"]) == 2
    assert "give --dt <step in s>" in capsys.readouterr().err
    assert cli.main(["record", "v.csv", "--measures", "--dt", "0.01", "--quiet"]) == 0


UNIT_NAMES = list(units.ACCELERATION_UNITS)


@given(
    unit=st.sampled_from(list(SPELLINGS)),
    values=st.lists(
        st.floats(-1e6, 1e6, allow_nan=False, allow_subnormal=False), min_size=2, max_size=30
    ),
    delimiter=st.sampled_from([",", ";", "\t"]),
    bracket=st.sampled_from(["[]", "()"]),
)
def test_property_header_units_convert_by_their_definition(
    tmp_path_factory, unit, values, delimiter, bracket
):
    path = tmp_path_factory.mktemp("p") / "r.csv"
    header = f"t{delimiter}acc {bracket[0]}{unit}{bracket[1]}"
    rows = [f"{0.01 * k!r}{delimiter}{v!r}" for k, v in enumerate(values)]
    path.write_text(header + "\n" + "\n".join(rows) + "\n")
    record = records.read_record(path, length="mm")
    np.testing.assert_allclose(
        record.ag, np.array(values) * SPELLINGS[unit] / 0.001, rtol=1e-15, atol=0
    )


@given(
    unit=st.sampled_from(UNIT_NAMES),
    target=st.sampled_from(UNIT_NAMES),
    values=st.lists(st.floats(-1e3, 1e3, allow_nan=False), min_size=2, max_size=20),
)
def test_property_written_records_read_back_in_any_unit(tmp_path_factory, unit, target, values):
    folder = tmp_path_factory.mktemp("w")
    t = 0.005 * np.arange(len(values))
    records.write_csv(folder / "r.csv", t, values, unit=unit, note="a note\nsecond line")
    back = records.read_record(folder / "r.csv")  # in m/s^2
    np.testing.assert_allclose(
        back.ag * units.acceleration_conversion("m/s^2", target),
        np.array(values) * units.acceleration_conversion(unit, target),
        rtol=1e-14,
        atol=1e-300,
    )
    # conversions compose, and go back and forth
    there = units.acceleration_conversion(unit, target)
    assert there * units.acceleration_conversion(target, unit) == pytest.approx(1.0, rel=1e-15)
    assert units.canonical(units.canonical(unit)) == units.canonical(unit) == unit


@pytest.mark.parametrize("module", ["specdyn.units", "specdyn.intensity", "specdyn.processing"])
def test_numpydoc_sections_of_the_record_modules(module):
    checks = {"GL06", "GL07", "GL08", "SS01", "PR01", "PR02", "PR03", "PR04", "PR07"}
    loaded = importlib.import_module(module)
    names = [
        f"{module}.{name}"
        for name, value in vars(loaded).items()
        if inspect.isfunction(value) and value.__module__ == module and not name.startswith("_")
    ]
    assert names
    errors = [
        f"{name}: {code} {message}"
        for name in names
        for code, message in validate(name)["errors"]
        if code in checks
    ]
    assert not errors, "\n".join(errors)


def test_unit_error_messages():
    with pytest.raises(units.UnitError, match=re.escape("unknown length unit 'yd'")):
        units.length_factor("yd")
    assert units.time_factor("msec") == 0.001 and units.length_factor("in") == 0.0254
    assert units.header_unit("a (m/s^2)") == ("a", "m/s^2")


@pytest.mark.parametrize(
    ("requested", "length", "name", "factor"),
    [
        (None, "m", "m/s^2", 1.0),
        (None, "cm", "cm/s^2", 1.0),
        ("g", "m", "g", 1 / 9.80665),
        ("G", "cm", "g", 1 / 980.665),
        ("cm/s2", "m", "cm/s^2", 100.0),
        ("gal", "mm", "gal", 0.1),
        ("ft/s^2", "m", "ft/s^2", 1 / 0.3048),
    ],
)
def test_acceleration_unit_of_results_in_a_length(requested, length, name, factor):
    # the factors by hand: g = 9.80665 m/s^2 exactly, 1 ft = 0.3048 m exactly, 1 gal = 1 cm/s^2
    got_name, got_factor = units.acceleration_unit(requested, length)
    assert got_name == name
    np.testing.assert_allclose(got_factor, factor, rtol=1e-15)


def test_acceleration_unit_refuses_an_unknown_unit():
    with pytest.raises(units.UnitError, match="unknown acceleration unit 'furlong'"):
        units.acceleration_unit("furlong", "m")
