"""The job list: ``JOBS.csv`` rows (columns ``job, command, input, options``) to checked command lines."""

from __future__ import annotations

import contextlib
import io
import re
import shlex
from dataclasses import dataclass
from pathlib import Path

import pandas as pd

from tunnelid.errors import InputError

__all__ = ["Job", "read_jobs", "jobs_for_inputs", "JOB_NAME"]

#: A job name is also a folder name: letters, digits, ``._-``, not starting with a dot.
JOB_NAME = re.compile(r"^[A-Za-z0-9_-][A-Za-z0-9._-]*$")
_COLUMNS = ("job", "command", "input", "options")
_OUTPUT_OPTIONS = ("-o", "--output")


@dataclass(frozen=True)
class Job:
    """One command of a batch.

    Attributes
    ----------
    name : str
        Unique name; the job's output folder is ``OUT/<name>/``.
    command : tuple of str
        The sub-command words, e.g. ``("fit", "flutter")``.
    input : Path
        The input path (absolute).
    options : tuple of str
        The rest of the command line, as typed (no ``-o``: the batch gives the output folder).
    """

    name: str
    command: tuple
    input: Path
    options: tuple = ()

    def argv(self, output) -> list[str]:
        """The command line for :func:`tunnelid.cli.main.main`, writing to ``output``.

        Parameters
        ----------
        output : str or Path
            The output folder.

        Returns
        -------
        list of str
            ``command + [input] + options + ["-o", output]``.
        """
        return [*self.command, str(self.input), *self.options, "-o", str(output)]

    def signature(self) -> list[str]:
        """The command line without its output folder: a changed signature means a changed job.

        Returns
        -------
        list of str
        """
        return [*self.command, str(self.input), *self.options]


def _check_command_line(job: Job, *, file, line) -> None:
    """Parse the job's command line with the real parser: a bad command or option fails here."""
    from tunnelid.cli.main import build_parser

    if job.command[:1] == ("batch",):
        raise InputError("a batch job cannot be a batch", file=file, line=line, column="command")
    if any(o in _OUTPUT_OPTIONS or o.startswith("--output=") for o in job.options):
        raise InputError("options must not set -o/--output: each job writes to OUT/<job>/", file=file,
                         line=line, column="options")
    messages = io.StringIO()
    try:
        with contextlib.redirect_stderr(messages), contextlib.redirect_stdout(io.StringIO()):
            build_parser().parse_args(job.argv("OUT"))
    except SystemExit:
        text = [s for s in messages.getvalue().splitlines() if s.strip()]
        reason = text[-1].split("error: ", 1)[-1] if text else "not a valid command line"
        raise InputError(f"'tunnelid {' '.join(job.signature())}': {reason}", file=file, line=line) from None


def read_jobs(path) -> tuple[Job, ...]:
    """Read and check a job list.

    Parameters
    ----------
    path : str or Path
        ``JOBS.csv``: columns ``job`` (unique name), ``command`` (e.g. ``fit flutter``), ``input``
        (relative to the file's folder, or absolute) and optionally ``options`` (as typed).

    Returns
    -------
    tuple of Job
        In the order of the file.

    Raises
    ------
    InputError
        Naming the file, line and column of a missing column, empty or duplicate name, or a
        command line the parser rejects.
    """
    path = Path(path)
    if not path.is_file():
        raise InputError("job list not found", file=path)
    try:
        frame = pd.read_csv(path, dtype=str, keep_default_na=False, skipinitialspace=True)
    except (pd.errors.ParserError, pd.errors.EmptyDataError, UnicodeDecodeError) as error:
        raise InputError(f"not a readable CSV file ({str(error).splitlines()[0]})", file=path) from None
    frame.columns = [str(c).strip() for c in frame.columns]
    for column in ("job", "command", "input"):
        if column not in frame.columns:
            raise InputError(f"missing column '{column}' (expected {', '.join(_COLUMNS)})", file=path, line=1)
    unknown = [c for c in frame.columns if c not in _COLUMNS]
    if unknown:
        raise InputError(f"unknown column(s) {', '.join(unknown)} (expected {', '.join(_COLUMNS)})",
                         file=path, line=1)
    if frame.empty:
        raise InputError("the job list has no jobs", file=path)
    jobs, seen = [], {}
    for index, row in frame.iterrows():
        line = int(index) + 2
        name = row["job"].strip()
        if not JOB_NAME.match(name):
            raise InputError(f"job name {name!r} is not a folder name (letters, digits, ._- ; no leading dot)",
                             file=path, line=line, column="job")
        if name in seen:
            raise InputError(f"job name '{name}' repeats line {seen[name]}", file=path, line=line, column="job")
        seen[name] = line
        command = tuple(row["command"].split())
        if not command:
            raise InputError("empty command", file=path, line=line, column="command")
        if not row["input"].strip():
            raise InputError("empty input", file=path, line=line, column="input")
        try:
            options = tuple(shlex.split(row.get("options", "") or ""))
        except ValueError as error:
            raise InputError(f"options: {error}", file=path, line=line, column="options") from None
        job = Job(name=name, command=command, input=(path.parent / row["input"].strip()).resolve(),
                  options=options)
        _check_command_line(job, file=path, line=line)
        jobs.append(job)
    return tuple(jobs)


def _unique_names(inputs) -> list[str]:
    names, used = [], set()
    for item in inputs:
        base = re.sub(r"[^A-Za-z0-9._-]", "_", Path(item).resolve().name).lstrip(".") or "job"
        name, k = base, 2
        while name in used:
            name, k = f"{base}-{k}", k + 1
        used.add(name)
        names.append(name)
    return names


def jobs_for_inputs(command, inputs, options=()) -> tuple[Job, ...]:
    """The jobs of the shorthand ``tunnelid COMMAND INPUT... [options] -o OUT``: one per input.

    Parameters
    ----------
    command : sequence of str
        The sub-command words.
    inputs : sequence of str or Path
        The inputs; each job is named after its input's folder or file name (``-2``, ``-3`` for
        repeats).
    options : sequence of str
        The options, shared by every job.

    Returns
    -------
    tuple of Job
    """
    return tuple(Job(name=name, command=tuple(command), input=Path(item).resolve(), options=tuple(options))
                 for name, item in zip(_unique_names(inputs), inputs))
