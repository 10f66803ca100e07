"""`specdyn.psd.psd_from_text`: the PSD descriptions of `specdyn random --psd`, against the
closed forms of white noise and the Kanai-Tajimi spectrum, and its messages."""

import re

import numpy as np
import pytest

from specdyn.psd import psd_from_text

G = 9.80665  # m/s^2


def test_white_noise_with_and_without_a_highest_frequency():
    f = np.array([0.0, 1.0, 9.99, 10.0, 10.01, 500.0])
    np.testing.assert_allclose(psd_from_text("white:G0=0.02")(f), 0.02, rtol=1e-15)
    limited = psd_from_text("white: G0=0.02 , f_max=10")(f)
    np.testing.assert_allclose(limited, [0.02, 0.02, 0.02, 0.02, 0.0, 0.0], rtol=1e-15)
    in_g = psd_from_text("white:G0=0.5", units="g^2/Hz")(np.array([3.0]))
    np.testing.assert_allclose(in_g, 0.5 * G**2, rtol=1e-14)


def test_kanai_tajimi_against_its_closed_form():
    G0, wg, zg = 0.01, 15.6, 0.6
    f = np.array([0.0, 0.5, 2.48, 7.0, 40.0])
    w = 2 * np.pi * f
    expected = (
        G0 * (wg**4 + 4 * zg**2 * wg**2 * w**2) / ((wg**2 - w**2) ** 2 + 4 * zg**2 * wg**2 * w**2)
    )
    got = psd_from_text(f"kanai-tajimi:G0={G0},omega_g={wg},zeta_g={zg}")(f)
    np.testing.assert_allclose(got, expected, rtol=1e-12)


def test_any_other_text_is_a_csv_table(tmp_path):
    table = tmp_path / "g.csv"
    table.write_text("f [Hz],G\n1,0.01\n10,0.01\n")
    np.testing.assert_allclose(psd_from_text(str(table))(np.array([2.0, 5.0])), 0.01)
    with pytest.raises(ValueError, match="PSD file not found"):
        psd_from_text(str(tmp_path / "white"))  # no colon: a file name


@pytest.mark.parametrize(
    ("text", "message"),
    [
        ("white:G=1", "psd 'white:G=1': expected KEY=VALUE with KEY among G0, f_max"),
        ("white:G0", "psd 'white:G0': expected KEY=VALUE with KEY among G0, f_max"),
        ("white:G0=abc", "psd 'white:G0=abc': G0='abc' is not a number"),
        ("white:f_max=3", "psd 'white:f_max=3': give G0"),
        ("kanai-tajimi:G0=0.01", "psd 'kanai-tajimi:G0=0.01': give omega_g, zeta_g"),
        (
            "kanai-tajimi:G0=1,omega_g=2,zeta_g=0.5,f_max=3",
            "psd 'kanai-tajimi:G0=1,omega_g=2,zeta_g=0.5,f_max=3': expected KEY=VALUE with "
            "KEY among G0, omega_g, zeta_g",
        ),
    ],
)
def test_a_bad_description_is_named(text, message):
    with pytest.raises(ValueError, match="^" + re.escape(message) + "$"):
        psd_from_text(text)


def test_a_bad_level_is_the_constructors_error():
    with pytest.raises(ValueError, match=r"^`G0` must be a finite number >= 0; got -1.0$"):
        psd_from_text("white:G0=-1")
