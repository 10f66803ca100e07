"""specdyn: dynamic response of linear discrete systems by the FFT-based spectral method.

``M u'' + C u' + K u (+ frequency-dependent terms) = f(t)``, ``u(t0) = u0``,
``u'(t0) = v0``, solved by the spectral
analysis method (SAM) of Lee, Kim & Cho (J. Sound Vib. 288, 2005) and by exact and
time-stepping reference methods, all through one entry point, `solve`.
"""

from specdyn import outputs, records
from specdyn.loads import PiecewiseLinear
from specdyn.memory import Fractional, FrequencyDependent, Hysteretic, Maxwell, PronyFit, fit_prony
from specdyn.response import Response
from specdyn.solve import METHODS, solve
from specdyn.spectra import ResponseSpectrum, response_spectrum
from specdyn.system import Modes, System

__version__ = "0.1.0"

__all__ = [
    "METHODS",
    "Fractional",
    "FrequencyDependent",
    "Hysteretic",
    "Maxwell",
    "PronyFit",
    "Modes",
    "PiecewiseLinear",
    "Response",
    "ResponseSpectrum",
    "System",
    "__version__",
    "fit_prony",
    "outputs",
    "records",
    "response_spectrum",
    "solve",
]
