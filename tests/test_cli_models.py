"""Model files through the command line: lumped masses and Rayleigh ratios in `specdyn
info`, ground-motion outputs and the peaks table of `specdyn solve`.

References: the library on the same model (`specdyn.io.read_model`, `sd.solve`) and the
identities a_abs = a + r a_g and base shear = -r^T M a_abs.
"""

import numpy as np
import pytest

import specdyn as sd
from specdyn import cli
from systems import shear_stiffness_by_hand as stiffness_by_hand


def test_model_file_lumped_mass_and_rayleigh_ratios(tmp_path, capsys):
    model = tmp_path / "b.toml"
    model.write_text(
        "[system]\nmass = [1.2e5, 1.0e5, 0.8e5]\n"
        f"stiffness = {stiffness_by_hand().tolist()}\n"
        "damping = { rayleigh_ratios = { mode_numbers = [1, 3], ratios = [0.05, 0.05] } }\n"
        "[load]\npiecewise = { times = [0, 1], f1 = [1, 1] }\n"
        "[analysis]\ndt = 0.01\nduration = 1.0\n[output]\nfile = 'out.csv'\n"
    )
    assert cli.main(["info", str(model)]) == 0
    out = capsys.readouterr().out
    assert "Rayleigh damping C = alpha M + beta K: alpha = " in out
    assert "eff. mass" in out


def test_ground_motion_outputs_and_peaks_csv(tmp_path, capsys):
    import csv
    import shutil
    from pathlib import Path

    from specdyn import io
    from specdyn.outputs import ground_motion_outputs

    examples = Path(__file__).resolve().parent.parent / "examples"
    for name in ("frame-elcentro.toml", "elcentro-ns.csv", "frame-K.mtx"):
        shutil.copy(examples / name, tmp_path / name)
    text = (tmp_path / "frame-elcentro.toml").read_text()
    text = text.replace("[output]", '[output]\nsummary = "peaks.csv"\ndrifts = true')
    (tmp_path / "frame-elcentro.toml").write_text(text)
    # the samples' peaks (the default, exact between samples, is tested in test_storeys)
    args = ["solve", str(tmp_path / "frame-elcentro.toml"), "--quiet", "--no-plot"]
    assert cli.main(args + ["--samples-only-peaks"]) == 0
    model = io.read_model(tmp_path / "frame-elcentro.toml")
    response = sd.solve(model.system, model.t, model.force, method=model.method, **model.options)
    ag, r = model.ground
    outputs = ground_motion_outputs(model.system, response, ag, r)
    # independent identities: a_abs = a + r a_g; the base shear balances the inertia forces
    np.testing.assert_allclose(outputs["a_abs"], response.a + np.outer(r, ag), rtol=1e-14)
    inertia = -(r @ (model.system.M @ outputs["a_abs"]))
    np.testing.assert_allclose(
        outputs["base_shear"], inertia, rtol=0, atol=1e-9 * np.abs(inertia).max()
    )
    with open(tmp_path / "peaks.csv") as handle:
        rows = list(csv.DictReader(handle))
    table = {
        (row["quantity"], int(row["dof"])): (float(row["peak"]), float(row["time"])) for row in rows
    }
    histories = {"u": response.u, "v": response.v, "a": response.a, "a_abs": outputs["a_abs"]}
    histories["drift"] = np.diff(response.u, axis=0, prepend=0.0)
    for quantity, values in histories.items():
        for dof, row in enumerate(values, start=1):
            peak, time = table[(quantity, dof)]
            assert peak == pytest.approx(np.abs(row).max(), rel=1e-5)
            assert abs(row[np.searchsorted(response.t, time - 1e-12)]) == pytest.approx(
                peak, rel=1e-5
            )
    peak, _ = table[("base_shear", 0)]
    assert peak == pytest.approx(np.abs(outputs["base_shear"]).max(), rel=1e-5)
    assert not (tmp_path / "frame-elcentro.png").exists()  # --no-plot
    header = (tmp_path / "frame-elcentro.csv").read_text().splitlines()[0].split(",")
    assert header[-3:] == ["a_abs1", "a_abs2", "a_abs3"]
    data = np.loadtxt(tmp_path / "frame-elcentro.csv", delimiter=",", skiprows=1)
    np.testing.assert_allclose(
        data[:, -3:].T, outputs["a_abs"], rtol=0, atol=1e-9 * np.abs(outputs["a_abs"]).max()
    )
