"""Result sets on disk: written aside, published whole, never half.

A result set is a results file ``NAME.h5`` and its figure folder ``NAME/``
beside it (the file must end in ``.h5``, so the two can never be the same
path). A command writes the whole set into a private temporary folder beside
the targets, named ``.halfcar-tmp-<pid>-<random>``, and publishes it only
when it is complete:

* the figure folder is claimed by renaming the new one into place, which
  fails if a non-empty folder is there; the file by a hard link, which fails
  if a file is there (both atomic: of two runs for one path, one wins and
  the other is told the set exists, and nothing of either is lost);
* with ``force`` the old set is moved aside first and deleted only once the
  new one is in place (restored if publishing fails); the figure folder is
  replaced whole, so no stale figure survives;
* on any error or signal the temporary folder is removed; one left by a
  killed process (SIGKILL) carries its pid and is removed by the next run
  that writes there once that process is gone.

Files and folders get the permissions the user's umask gives.
"""

import errno
import os
import secrets
import shutil
from pathlib import Path

#: Prefix of the temporary folders (recognisable, hidden).
TEMP_PREFIX = ".halfcar-tmp-"


class OutputError(Exception):
    """The output cannot be written (a path problem, or the set exists)."""


class OutputExists(OutputError, FileExistsError):
    """A result set (or part of one) is already at the target."""


def set_paths(results):
    """``(file, figure folder)`` of a result set from its ``.h5`` path."""
    results = Path(results)
    if results.suffix != ".h5" or results.name == ".h5":
        raise OutputError(f"{results}: a results file name must end in .h5 (its figures go "
                          f"in the folder of the same name without it)")
    return results, results.with_suffix("")


def _alive(pid):
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        return True
    return True


def clean_stale(folder):
    """Remove temporary folders of processes that are gone (SIGKILL); return
    how many."""
    removed = 0
    try:
        entries = list(Path(folder).iterdir())
    except OSError:
        return 0
    for entry in entries:
        if not entry.name.startswith(TEMP_PREFIX):
            continue
        try:
            pid = int(entry.name[len(TEMP_PREFIX):].split("-")[0])
        except ValueError:
            continue
        if pid != os.getpid() and not _alive(pid):
            shutil.rmtree(entry, ignore_errors=True)
            removed += 1
    return removed


def _reason(err):
    return err.strerror or str(err)


class ResultSet:
    """A result set being written: ``file`` and ``figures`` are where to
    write it (inside a private temporary folder); :meth:`publish` puts it in
    place. Use as a context manager: leaving it removes the temporaries.

    Parameters
    ----------
    results : path-like or None
        The ``.h5`` target; None for a set of figures only.
    figures : path-like or None
        The figure folder target (default: ``results`` without ``.h5``).
    force : bool
        Replace an existing set (once the new one is complete).
    """

    def __init__(self, results=None, figures=None, force=False, with_figures=True):
        if results is not None:
            self.target_file, default = set_paths(results)
            self.target_figures = None
            if with_figures:
                self.target_figures = Path(figures) if figures is not None else default
        else:
            self.target_file = None
            self.target_figures = Path(figures)
        self.force = force
        self.folder = (self.target_file or self.target_figures).parent
        self._temp = None
        self.check_targets()

    # ---- before anything is computed ----
    def check_targets(self):
        """Refuse early what publishing would refuse (the set exists without
        ``force``, a target of the wrong kind) and probe that the folder can
        be written: the same checks run again, atomically, at the end."""
        for path, kind in ((self.target_file, "file"), (self.target_figures, "folder")):
            if path is None:
                continue
            if path.exists() or path.is_symlink():
                if kind == "file" and not path.is_file():
                    raise OutputError(f"{path}: exists and is not a file")
                if kind == "folder" and not path.is_dir():
                    what = (f"the figures of {self.target_file} go there"
                            if self.target_file is not None else "the output folder")
                    raise OutputError(f"{path}: exists and is not a folder ({what})")
                if not self.force and (kind == "file" or any(path.iterdir())):
                    raise OutputExists(f"{path}: exists (use --force to replace the set)")
        try:
            self.folder.mkdir(parents=True, exist_ok=True)
        except OSError as err:
            raise OutputError(f"{self.folder}: cannot create the output folder: "
                              f"{_reason(err)}") from None
        if not os.access(self.folder, os.W_OK | os.X_OK):
            raise OutputError(f"{self.folder}: cannot write there: permission denied")

    def __enter__(self):
        clean_stale(self.folder)
        name = f"{TEMP_PREFIX}{os.getpid()}-{secrets.token_hex(4)}"
        try:
            self._temp = self.folder / name
            self._temp.mkdir()
        except OSError as err:
            raise OutputError(f"{self.folder}: cannot write there: {_reason(err)}") from None
        self.figures = None
        if self.target_figures is not None:
            self.figures = self._temp / self.target_figures.name
            self.figures.mkdir()
        self.file = (self._temp / self.target_file.name) if self.target_file else None
        return self

    def __exit__(self, *exc):
        if self._temp is not None:
            shutil.rmtree(self._temp, ignore_errors=True)
            self._temp = None
        return False

    # ---- at the end ----
    def publish(self):
        """Put the complete set in place (module docstring). Raises
        :class:`OutputExists` if another run got there first, and
        :class:`OutputError` for other path problems."""
        aside = self._temp / "replaced"
        aside.mkdir()
        moved = []
        try:
            if self.force:
                for target in (self.target_file, self.target_figures):
                    if target is not None and (target.exists() or target.is_symlink()):
                        os.rename(target, aside / target.name)
                        moved.append(target)
            self._claim_folder()
            try:
                self._claim_file()
            except BaseException:
                if self.figures is not None:
                    os.rename(self.target_figures, self.figures)
                raise
        except BaseException:
            for target in moved:  # put the old set back
                if not (target.exists() or target.is_symlink()):
                    os.rename(aside / target.name, target)
            raise

    def _claim_folder(self):
        if self.figures is None:
            return
        try:
            os.rename(self.figures, self.target_figures)
        except OSError as err:
            if err.errno in (errno.ENOTEMPTY, errno.EEXIST, errno.ENOTDIR, errno.EISDIR):
                raise OutputExists(f"{self.target_figures}: exists (another run wrote it; "
                                   "use --force to replace the set)") from None
            raise OutputError(f"{self.target_figures}: cannot publish: {_reason(err)}") from None

    def _claim_file(self):
        if self.file is None:
            return
        try:
            os.link(self.file, self.target_file)
        except FileExistsError:
            raise OutputExists(f"{self.target_file}: exists (another run wrote it; use "
                               "--force to replace the set)") from None
        except OSError as err:
            if err.errno not in (errno.EPERM, errno.EXDEV, errno.ENOTSUP):
                raise OutputError(f"{self.target_file}: cannot publish: "
                                  f"{_reason(err)}") from None
            # No hard links here (some file systems): claim by O_EXCL and copy.
            try:
                fd = os.open(self.target_file, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o666)
            except FileExistsError:
                raise OutputExists(f"{self.target_file}: exists (another run wrote it; "
                                   "use --force to replace the set)") from None
            with os.fdopen(fd, "wb") as out, open(self.file, "rb") as src:
                shutil.copyfileobj(src, out)
