"""Many commands as one batch: a job list, one all-or-nothing output folder per job, resumable.

A job is a command line (``fit flutter CAMPAIGN --harmonics 5``) run in-process through the public
entry :func:`tunnelid.cli.main.main`; its output folder is treated as opaque. The jobs run serially
or on Dask (:mod:`tunnelid.batch.executors`); a job whose output is complete and whose inputs still
have the digests in its ``metadata.json`` is skipped, so an interrupted batch resumes.
"""

from tunnelid.batch.executors import make_executor
from tunnelid.batch.jobs import Job, jobs_for_inputs, read_jobs
from tunnelid.batch.runner import BATCH_COLUMNS, JobOutcome, is_up_to_date, run_batch, run_job

__all__ = ["Job", "JobOutcome", "BATCH_COLUMNS", "read_jobs", "jobs_for_inputs", "run_job", "run_batch",
           "is_up_to_date", "make_executor"]
