"""A short, seeded fuzz of the model-file reader: valid files with one key set to a value of
the wrong kind, or one key more. Each is read into a model or refused by `InputError` with
one line that starts with the file's name (never another exception, which the command line
would report as an internal error). The long differential fuzz against the reader before
the schema stays a script outside the suite."""

import json
import math
import random

import numpy as np
import pytest

from specdyn import io

SYSTEM = {"mass": [1.0, 2.0], "stiffness": [[3.0, -1.0], [-1.0, 1.0]]}
FRAME = {
    "nodes": [{"x": 0.0, "y": 0.0, "fix": "ux uy rz"}, {"x": 0.0, "y": 2.0}],
    "members": [
        {"kind": "beam", "nodes": [1, 2], "E": 2.1e11, "A": 0.01, "I": 8e-6, "rho": 7850.0}
    ],
}
LOADS = (
    {"piecewise": {"times": [0.0, 0.5], "f1": [1.0, 1.0]}},
    {"file": "f.csv"},
    {"ground": "g.csv", "direction": [1.0, 0.0]},
    {"support": [{"dof": 1, "displacement": "d.csv"}]},
)
JUNK = (True, "two", -1, 0, 2.5, math.inf, math.nan, [], [1, 2], [[1.0]], {"a": 1}, "f.csv")
EXTRA_KEYS = ("scale", "column", "dt", "skip_rows", "n_modes", "cutoff", "dofs", "tau", "bogus")
# force columns of a piecewise load: other digits, a frame's names, a dof that is not there
COLUMNS = ("f²", "f01", "f2", "f9", "f1.ux", "f2.rz", "fx", "f")


def toml(value) -> str:
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, float) and not math.isfinite(value):
        return "nan" if math.isnan(value) else ("inf" if value > 0 else "-inf")
    if isinstance(value, (int, float)):
        return repr(value)
    if isinstance(value, str):
        return json.dumps(value)
    if isinstance(value, list):
        return "[" + ", ".join(map(toml, value)) + "]"
    return "{ " + ", ".join(f"{json.dumps(k)} = {toml(v)}" for k, v in value.items()) + " }"


def document(rng: random.Random) -> dict:
    frame = rng.random() < 0.3
    doc = {"frame": json.loads(json.dumps(FRAME))} if frame else {"system": dict(SYSTEM)}
    load = json.loads(json.dumps(rng.choice(LOADS[:2] if frame else LOADS)))
    if frame and "piecewise" in load:
        load["piecewise"] = {"times": [0.0, 0.5], "f2.ux": [1.0, 1.0]}
    doc["load"] = load
    if "piecewise" in load:
        doc["analysis"] = {"dt": 0.1, "duration": 1.0}
    doc["output"] = {"dofs": ["2.uy"] if frame else [2]}
    if not frame and rng.random() < 0.5:
        doc["system"]["damping"] = rng.choice(({"rayleigh": [0.1, 0.01]}, {"modal": 0.05}))
    return doc


def mutate(doc: dict, rng: random.Random) -> None:
    section = "load" if rng.random() < 0.4 else rng.choice(sorted(doc))
    table = doc[section]
    if section == "frame" and rng.random() < 0.7:  # inside one [[frame.*]] table
        table = rng.choice(table[rng.choice(sorted(table))])
    elif section == "load" and "support" in table and rng.random() < 0.5:
        table = table["support"][0]
    elif section == "load" and "piecewise" in table and rng.random() < 0.7:
        column = rng.choice(COLUMNS)
        table["piecewise"][column] = rng.choice(([1.0, 0.0], [1.0], rng.choice(JUNK)))
        return
    key = rng.choice(sorted(table) + list(EXTRA_KEYS))
    table[key] = rng.choice(JUNK)


def write(path, doc: dict) -> None:
    lines = []
    for section, table in doc.items():
        lines.append(f"[{section}]")
        lines += [f"{json.dumps(key)} = {toml(value)}" for key, value in table.items()]
    path.write_text("\n".join(lines) + "\n")


@pytest.mark.parametrize("seed", range(3))
def test_a_mutated_model_file_is_read_or_refused_in_one_line(tmp_path, seed):
    (tmp_path / "f.csv").write_text("t,f1\n0,1\n0.1,2\n0.2,0\n")
    (tmp_path / "g.csv").write_text("t,ag\n0,0\n0.1,1\n0.2,0\n")
    (tmp_path / "d.csv").write_text("t,d\n0,0\n0.1,0.01\n0.2,0\n")
    rng = random.Random(seed)
    outcomes = {"read": 0, "refused": 0}
    for case in range(100):
        doc = document(rng)
        for _ in range(rng.choice((0, 1, 1, 2))):
            mutate(doc, rng)
        path = tmp_path / f"m{case}.toml"
        write(path, doc)
        try:
            model = io.read_model(path)
        except io.InputError as exc:
            message = str(exc)
            assert message.startswith(f"{path}: ") and "\n" not in message, message
            outcomes["refused"] += 1
            continue
        assert model.u0.shape == (model.system.n_dof,)
        assert np.all(np.isfinite(model.t))
        outcomes["read"] += 1
    assert outcomes["read"] and outcomes["refused"]  # both kinds were tried
