"""Files: model files (TOML, checked by the schema of `specdyn.io.schema`), matrices and
records on disk, and response files.

Every problem with a file raises `InputError` with a message that starts with the file's
name and says what is wrong, so that the command line can print it as one line.
"""

from specdyn._errors import InputError
from specdyn.io.load_table import MAX_SAMPLES
from specdyn.io.model_file import (
    Model,
    _model_units,
    _read_document,
    _storey_heights,
    load_for_record,
    read_model,
    read_structure,
    read_system_file,
)
from specdyn.io.schema import LOAD_KINDS, MEMORY_KEYS, SUPPORT_KINDS
from specdyn.io.system_table import read_matrix
from specdyn.io.system_table import vector as _vector
from specdyn.io.writers import (
    current_umask,
    output_columns,
    write_all,
    write_peaks,
    write_response,
)
from specdyn.record_files import read_record, read_record_with_units

__all__ = [
    "InputError",
    "LOAD_KINDS",
    "MAX_SAMPLES",
    "MEMORY_KEYS",
    "Model",
    "SUPPORT_KINDS",
    "current_umask",
    "load_for_record",
    "output_columns",
    "read_matrix",
    "read_model",
    "read_record",
    "read_record_with_units",
    "read_structure",
    "read_system_file",
    "write_all",
    "write_peaks",
    "write_response",
]
# _model_units, _read_document, _storey_heights and _vector stay importable for callers that
# used them before read_structure existed.
_PRIVATE = (_model_units, _read_document, _storey_heights, _vector)
