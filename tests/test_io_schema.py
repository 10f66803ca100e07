"""The model file's schema (specdyn.io.schema) is what the reader takes: every key it lists
is read, every key it does not list is refused with the schema's list, each checked key's
bad value is refused naming FILE: [section] key, its defaults are what a file without the
key gets, and the generated reference page lists every key. The io package imports no
solver."""

import sys
from pathlib import Path

import numpy as np
import pytest

import specdyn as sd
from specdyn import io
from specdyn.io import schema
from specdyn.io.reference import model_file_reference

sys.path.insert(0, str(Path(__file__).resolve().parent))
from test_layout import imports_of, module_names  # noqa: E402

BASE = {
    "system": "mass = [1.0, 2.0]\nstiffness = [[3.0, -1.0], [-1.0, 1.0]]\n",
    "load": "piecewise = { times = [0.0, 1.0], f1 = [0.0, 1.0] }\n",
    "analysis": "dt = 0.1\nduration = 1.0\n",
}


def write(tmp_path, extra: dict | None = None, replace: dict | None = None) -> Path:
    sections = {name: text for name, text in BASE.items()}
    sections.update(replace or {})
    for name, text in (extra or {}).items():
        sections[name] = sections.get(name, "") + text
    body = "".join(f"[{name}]\n{text}\n" for name, text in sections.items() if text is not None)
    path = tmp_path / "m.toml"
    path.write_text(body)
    (tmp_path / "r.csv").write_text("t,ag\n0,0\n0.1,1\n0.2,0\n")
    return path


# A value of the right type for each key of the top-level sections, written as TOML: the
# reader may still refuse a combination (e.g. a ground key with a piecewise load), but never
# as an unknown key.
GOOD = {
    ("system", "mass"): "[1.0, 2.0]",
    ("system", "stiffness"): "[[3.0, -1.0], [-1.0, 1.0]]",
    ("system", "damping"): "{ rayleigh = [0.1, 0.01] }",
    ("system", "n_modes"): "2",
    ("system", "modes"): "2",
    ("system", "cutoff"): "100.0",
    ("system", "memory"): '[{ kind = "maxwell", stiffness = [[0.1, 0], [0, 0.1]], tau = 0.2 }]',
    ("system", "storey_heights"): "[3.0, 3.0]",
    ("frame", "nodes"): '[{ x = 0.0, y = 0.0, fix = "ux uy rz" }, { x = 1.0, y = 0.0 }]',
    ("frame", "members"): '[{ kind = "rod", nodes = [1, 2], E = 1.0, A = 1.0, rho = 1.0 }]',
    ("frame", "masses"): "[{ node = 2, m = 1.0 }]",
    ("frame", "springs"): '[{ node = 2, dof = "ux", k = 1.0 }]',
    ("frame", "dashpots"): '[{ node = 2, dof = "ux", c = 1.0 }]',
    ("frame", "throw_offs"): "[{ node = 2, E = 1.0, A = 1.0, rho = 1.0, angle = 0.0 }]",
    ("initial", "displacement"): "[0.1, 0.0]",
    ("initial", "velocity"): "[0.0, 0.2]",
    ("load", "file"): '"r.csv"',
    ("load", "piecewise"): "{ times = [0.0, 1.0], f1 = [0.0, 1.0] }",
    ("load", "ground"): '"r.csv"',
    ("load", "direction"): "[1.0, 1.0]",
    ("load", "column"): '"ag"',
    ("load", "scale"): "2.0",
    ("load", "dt"): "0.1",
    ("load", "skip_rows"): "0",
    ("load", "support"): '[{ dof = 1, acceleration = "r.csv" }]',
    ("analysis", "method"): '"modal"',
    ("analysis", "dt"): "0.1",
    ("analysis", "duration"): "1.0",
    ("output", "file"): '"out.csv"',
    ("output", "plot"): '"out.png"',
    ("output", "dofs"): "[1]",
    ("output", "summary"): '"peaks.csv"',
    ("output", "drifts"): "false",
    ("units", "length"): '"cm"',
    ("units", "time"): '"s"',
    ("units", "acceleration"): '"g"',
}


def every_key():
    for section in schema.TOP_LEVEL.values():
        for name in section.key_names:
            yield section.name, name


def test_every_schema_key_has_a_sample_value():
    assert set(every_key()) == set(GOOD)


@pytest.mark.filterwarnings("ignore::FutureWarning")
@pytest.mark.parametrize(("section", "key"), sorted(GOOD))
def test_every_key_of_the_schema_is_read(tmp_path, section, key):
    replace = {}
    if section == "load":  # one load only: the key on its own
        replace = {"load": f"{key} = {GOOD[section, key]}\n"}
        extra = {}
    elif section == "system" and key in ("mass", "stiffness"):
        lines = BASE["system"].splitlines()
        replace = {"system": "\n".join(ln for ln in lines if not ln.startswith(key)) + "\n"}
        extra = {section: f"{key} = {GOOD[section, key]}\n"}
    elif section == "analysis" and key in ("dt", "duration"):
        extra = {}
    elif section == "frame":  # a frame in place of [system], with the key under test
        frame = {k: GOOD["frame", k] for k in ("nodes", "members")} | {key: GOOD[section, key]}
        replace = {"system": None, "frame": "".join(f"{k} = {v}\n" for k, v in frame.items())}
        extra = {}
    else:
        extra = {section: f"{key} = {GOOD[section, key]}\n"}
    path = write(tmp_path, extra, replace)
    try:
        io.read_model(path)
    except io.InputError as exc:
        assert "unknown key" not in str(exc)


@pytest.mark.parametrize("section", sorted(schema.TOP_LEVEL))
def test_a_key_not_in_the_schema_is_refused_with_the_schemas_list(tmp_path, section):
    path = write(tmp_path, {section: "no_such_key = 1\n"})
    with pytest.raises(io.InputError) as caught:
        io.read_model(path)
    message = str(caught.value)
    assert message.startswith(f"{path}: ")
    assert "no_such_key" in message
    if section != "analysis":  # [analysis] lists the method's options with its own keys
        listed = message.rpartition("(valid: ")[2].rstrip(")").split(", ")
        assert sorted(listed) == sorted(schema.TOP_LEVEL[section].key_names)
    else:
        for key in schema.ANALYSIS.key_names:
            assert key in message


def checked_keys():
    for section in schema.TOP_LEVEL.values():
        for key in section.keys:
            if key.check is not schema.as_given:
                yield section.name, key.name


@pytest.mark.parametrize(("section", "key"), sorted(checked_keys()))
def test_a_bad_value_is_refused_naming_the_file_section_and_key(tmp_path, section, key):
    bad = "[[1, 2]]"  # a list of lists is no number, flag, name or unit
    if section == "load":
        replace = (
            {"load": f'ground = "r.csv"\n{key} = {bad}\n'}
            if key != "ground"
            else {"load": f"ground = {bad}\n"}
        )
        if key == "file":
            replace = {"load": f"file = {bad}\n"}
        path = write(tmp_path, replace={**replace, "analysis": ""})
    else:
        path = write(tmp_path, {section: f"{key} = {bad}\n"})
    with pytest.raises(io.InputError, match=r"\[\[1, 2\]\]") as caught:
        io.read_model(path)
    assert str(caught.value).startswith(f"{path}: [{section}] {key}")


def test_a_file_without_the_optional_keys_gets_the_schemas_defaults(tmp_path):
    model = io.read_model(write(tmp_path))
    assert model.method == schema.ANALYSIS.key("method").default
    assert model.drifts is schema.OUTPUT.key("drifts").default
    np.testing.assert_array_equal(model.u0, np.zeros(2))  # "zeros"
    np.testing.assert_array_equal(model.v0, np.zeros(2))
    assert model.system.C.tolist() == [[0.0, 0.0], [0.0, 0.0]]  # damping default 0
    # [load] scale 1 and skip_rows 0: the record as written
    path = write(tmp_path, replace={"load": 'ground = "r.csv"\n', "analysis": ""})
    t, force, (ag, direction) = io.load_for_record(io.read_model(path), tmp_path / "r.csv")
    np.testing.assert_array_equal(ag, [0.0, 1.0, 0.0])
    np.testing.assert_array_equal(direction, np.ones(2))  # "ones"
    assert schema.LOAD.key("scale").default == 1.0
    # [units] length "m": no conversion of a record without a unit
    assert schema.UNITS.key("length").default == "m"


def test_units_are_converted_by_the_declared_length(tmp_path):
    header = "t,ag [m/s^2]\n0,0\n0.1,1\n0.2,0\n"
    path = write(
        tmp_path, {"units": 'length = "cm"\n'}, {"load": 'ground = "h.csv"\n', "analysis": ""}
    )
    (tmp_path / "h.csv").write_text(header)
    ag, _ = io.read_model(path).ground
    np.testing.assert_allclose(ag, [0.0, 100.0, 0.0])  # 1 m/s^2 = 100 cm/s^2


def test_the_reference_page_lists_every_section_and_key_with_its_default():
    page = model_file_reference()
    for section in schema.SECTIONS:
        assert f"``{section.title}``" in page
        for key in section.keys:
            assert f"   * - ``{key.name}``" in page
    # a default as the reader uses it: e.g. [analysis] method "sam", [load] scale 1.0
    block = page.split("``[analysis]``")[1]
    assert '``"sam"``' in block.split("* - ``dt``")[0]
    for options in sd.METHODS.values():  # every method's options named
        for option in options.options:
            assert option.name in page


def test_the_methods_options_in_the_schema_are_the_solvers():
    from specdyn.method_options import OPTIONS_BY_METHOD

    assert tuple(OPTIONS_BY_METHOD) == tuple(sd.METHODS)
    for name, method in sd.METHODS.items():
        assert method.options == OPTIONS_BY_METHOD[name]


def test_the_io_package_imports_no_solver():
    # models (System, Frame) and their numerics may be imported; the registry and the
    # solvers that `specdyn.solve` runs may not
    known = module_names()
    graph = {name: imports_of(name, path, set(known)) for name, path in known.items()}
    seen, todo = set(), [name for name in known if name.startswith("specdyn.io")]
    while todo:
        for other in graph[todo.pop()]:
            if other not in seen:
                seen.add(other)
                todo.append(other)
    solvers = {
        "specdyn.methods",
        "specdyn.solve",
        "specdyn.sam",
        "specdyn.sam.solver",
        "specdyn.modal",
        "specdyn.statespace",
        "specdyn.newmark",
        "specdyn.runge_kutta",
    }
    assert not seen & solvers, sorted(seen & solvers)
