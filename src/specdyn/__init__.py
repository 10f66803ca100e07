"""specdyn: dynamic response of linear discrete systems by the FFT-based spectral method.

``M u'' + C u' + K u (+ frequency-dependent terms) = f(t)``, ``u(t0) = u0``,
``u'(t0) = v0``, solved by the spectral
analysis method (SAM) of Lee, Kim & Cho (J. Sound Vib. 288, 2005) and by exact and
time-stepping reference methods, all through one entry point, `solve`.
"""

from __future__ import annotations

import sys
import types

# The public names and the module of each, imported on first use (PEP 562), so that
# `import specdyn` (and the command line's start, Ctrl-C included) is quick and light.
_LAZY = {
    "outputs": "specdyn.outputs",
    "records": "specdyn.records",
    "cqc_correlation": "specdyn.combination",
    "DesignSpectrum": "specdyn.design_spectra",
    "design_spectrum": "specdyn.design_spectra",
    "IntensityMeasures": "specdyn.intensity",
    "intensity_measures": "specdyn.intensity",
    "Frame": "specdyn.frame",
    "PiecewiseLinear": "specdyn.loads",
    "PSD": "specdyn.psd",
    "RandomResponse": "specdyn.random_vibration",
    "random_response": "specdyn.random_vibration",
    "Fractional": "specdyn.memory",
    "FrequencyDependent": "specdyn.memory",
    "Hysteretic": "specdyn.memory",
    "Maxwell": "specdyn.memory",
    "PronyFit": "specdyn.prony",
    "fit_prony": "specdyn.prony",
    "Response": "specdyn.response",
    "ResponseSpectrumAnalysis": "specdyn.rsa",
    "response_spectrum_analysis": "specdyn.rsa",
    "METHODS": "specdyn.methods",
    "Method": "specdyn.methods",
    "solve": "specdyn.solve",
    "ResponseSpectrum": "specdyn.spectrum_results",
    "response_spectrum": "specdyn.spectra",
    "RotatedSpectrum": "specdyn.rotd",
    "StoreyResponse": "specdyn.storeys",
    "storey_response": "specdyn.storeys",
    "SupportMotion": "specdyn.supports",
    "Modes": "specdyn.modal_analysis",
    "System": "specdyn.system",
    "modal_damping": "specdyn.build",
    "rayleigh": "specdyn.build",
    "rayleigh_from_mode_ratios": "specdyn.build",
    "rayleigh_from_ratios": "specdyn.build",
    "shear_building": "specdyn.build",
}
#: Names in `_LAZY` that are submodules themselves (the rest are attributes of theirs).
_SUBMODULES = ("outputs", "records")


def __getattr__(name: str) -> object:
    import importlib
    import importlib.util

    if name in _LAZY:
        module = importlib.import_module(_LAZY[name])
        value = module if name in _SUBMODULES else getattr(module, name)
    elif not name.startswith("_") and importlib.util.find_spec(f"specdyn.{name}") is not None:
        value = importlib.import_module(f"specdyn.{name}")  # any submodule, as before
    else:
        raise AttributeError(f"module 'specdyn' has no attribute {name!r}")
    globals()[name] = value
    return value


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(_LAZY))


class _Package(types.ModuleType):
    def __setattr__(self, name: str, value: object) -> None:
        # loading a submodule sets it as an attribute of its package: `specdyn.solve`
        # stays the function (as an eager `from specdyn.solve import solve` left it)
        if name in _LAZY and name not in _SUBMODULES and isinstance(value, types.ModuleType):
            return
        super().__setattr__(name, value)


sys.modules[__name__].__class__ = _Package

__version__ = "0.1.0"

__all__ = [
    "METHODS",
    "Method",
    "Fractional",
    "Frame",
    "FrequencyDependent",
    "Hysteretic",
    "Maxwell",
    "PronyFit",
    "Modes",
    "PiecewiseLinear",
    "PSD",
    "RandomResponse",
    "Response",
    "ResponseSpectrumAnalysis",
    "ResponseSpectrum",
    "RotatedSpectrum",
    "StoreyResponse",
    "SupportMotion",
    "System",
    "__version__",
    "cqc_correlation",
    "design_spectrum",
    "DesignSpectrum",
    "fit_prony",
    "IntensityMeasures",
    "intensity_measures",
    "modal_damping",
    "outputs",
    "random_response",
    "rayleigh",
    "rayleigh_from_mode_ratios",
    "rayleigh_from_ratios",
    "records",
    "response_spectrum",
    "response_spectrum_analysis",
    "shear_building",
    "solve",
    "storey_response",
]
