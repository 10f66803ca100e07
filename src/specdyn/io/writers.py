"""Response files: the response as CSV or NPZ, the table of peaks, and writing a set of
files all or none (a failure leaves the user's previous files as they were)."""

from __future__ import annotations

import csv
import os
import tempfile
from pathlib import Path

import numpy as np

from specdyn._errors import InputError


def write_peaks(path: Path, rows, labels=None) -> None:
    """peaks.csv: quantity,dof,peak,time (dof 1-based, or its name in `labels` (by 0-based
    dof: a frame's "N.ux"); 0 for the base shear)."""
    with open(path, "w", newline="") as handle:
        writer = csv.writer(handle)
        writer.writerow(["quantity", "dof", "peak", "time"])
        for quantity, dof, peak, time in rows:
            named = labels[dof - 1] if labels is not None and dof > 0 else dof
            writer.writerow([quantity, named, repr(peak), repr(time)])


def dof_label(dof: int, labels=None) -> str:
    """The name of 0-based `dof` in a response file's columns: its number from 1, or its
    name in `labels` (a frame's "N.ux")."""
    return str(dof + 1) if labels is None else labels[dof]


def output_columns(response, dofs, extra=None, labels=None) -> tuple[list[str], np.ndarray]:
    """Header t,u1..,v1..,a1.. (1-based dof numbers, or a frame's dof names from `labels`:
    t,u4.ux,..), then any `extra` quantities (name -> (n_dof, n_t), e.g. a_abs1..), and
    the matching (n_t, columns) data."""
    header = ["t"]
    columns = [response.t]
    quantities = {q: getattr(response, q) for q in "uva"} | dict(extra or {})
    for quantity, values in quantities.items():
        header += [f"{quantity}{dof_label(d, labels)}" for d in dofs]
        columns += [values[d] for d in dofs]
    return header, np.column_stack(columns)


def current_umask() -> int:
    """The process's umask, read without changing it (Linux: /proc/self/status)."""
    try:
        with open("/proc/self/status") as status:
            for line in status:
                if line.startswith("Umask:"):
                    return int(line.split()[1], 8)
    except OSError:
        pass
    return 0o022  # the usual default where it cannot be read without setting it


def write_all(writers, *, replace=os.replace) -> None:
    """Write each (path, write) through a temporary file beside it; rename them all only
    when every one has been written, so that a failure leaves no partial output: the files
    already replaced get their old contents back, new ones are removed.

    `replace` (``os.replace``) puts a file in place; a test passes one that fails.
    """
    for path, _ in writers:
        if path.is_dir():
            raise InputError(f"{path}: is a folder; give a file name")
    staged, backups, renamed = [], [], []
    try:
        for path, write in writers:
            path.parent.mkdir(parents=True, exist_ok=True)
            handle, name = tempfile.mkstemp(
                dir=path.parent, prefix=f".{path.stem}-", suffix=path.suffix
            )
            os.close(handle)
            temporary = Path(name)
            staged.append((temporary, path))
            write(temporary)
            # mkstemp makes the file private (0600): give it the mode of any new file
            os.chmod(temporary, 0o666 & ~current_umask())
        for staged_file, path in staged:
            backups.append(_keep_old(path))
            replace(staged_file, path)
            renamed.append(path)
    except BaseException:
        for path, backup in zip(renamed, backups):
            if backup is None:
                path.unlink(missing_ok=True)
            else:
                os.replace(backup, path)  # the old contents, as they were
        raise
    finally:
        for staged_file, _ in staged:
            staged_file.unlink(missing_ok=True)
        for backup in backups:
            if backup is not None:
                backup.unlink(missing_ok=True)


def _keep_old(path: Path) -> Path | None:
    """A hard link (or, where links are not allowed, a copy) of an existing `path` beside
    it, to restore it from; None when there is no such file."""
    if not path.is_file():
        return None
    handle, name = tempfile.mkstemp(
        dir=path.parent, prefix=f".{path.stem}-old-", suffix=path.suffix
    )
    os.close(handle)
    backup = Path(name)
    try:
        backup.unlink()
        os.link(path, backup)
    except OSError:
        import shutil

        shutil.copy2(path, backup)
    return backup


def write_response(path: Path, response, dofs, extra=None, labels=None) -> None:
    """The response as CSV (header t,u1..,v1..,a1.., then `extra` such as a_abs1.., full
    precision) or NPZ (arrays t, u, v, a at `dofs`, and dofs: their 1-based numbers), by
    suffix; with `labels` (by 0-based dof: a frame's "N.ux") the dofs by those names."""
    if path.suffix.lower() == ".npz":
        arrays = {name: values[dofs] for name, values in (extra or {}).items()}
        with open(path, "wb") as handle:
            np.savez(
                handle,
                t=response.t,
                u=response.u[dofs],
                v=response.v[dofs],
                a=response.a[dofs],
                dofs=np.array(dofs) + 1 if labels is None else np.array([labels[d] for d in dofs]),
                method=np.array(response.method),
                **arrays,
            )
        return
    header, data = output_columns(response, dofs, extra, labels)
    np.savetxt(path, data, delimiter=",", header=",".join(header), comments="", fmt="%.17g")
