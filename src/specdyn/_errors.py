"""The errors that the command line reports as the user's: one line, exit code 2."""


class InputError(ValueError):
    """A problem with an input file, named in the message."""


class DefectiveFormError(ValueError):
    """A system whose first-order form is (nearly) defective: its complex modes do not
    serve (the SAM's modal closed forms), matrix exponentials do."""


class LongStepWarning(UserWarning):
    """A record's step longer than every period of interest (a time column in
    milliseconds read as seconds?)."""


class UsageError(Exception):
    """A problem with the user's input, reported as one line and exit code 2."""


def raised_by_specdyn(exc: BaseException) -> bool:
    """Whether the innermost frame of `exc`'s traceback is in the specdyn package: a
    ValueError or TypeError of specdyn's own checks (the user's), not one from inside numpy
    or scipy (specdyn's failure)."""
    import os

    tb = exc.__traceback__
    if tb is None:
        return True  # raised without a traceback: by a check, not a crash
    while tb.tb_next is not None:
        tb = tb.tb_next
    package = os.path.dirname(os.path.abspath(__file__))
    return os.path.abspath(tb.tb_frame.f_code.co_filename).startswith(package + os.sep)
