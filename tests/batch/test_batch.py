"""The batch layer: mixed jobs on a local Dask cluster equal the serial commands; failures stay in
their job; an interrupted batch resumes without redoing finished jobs."""

import json
import shutil
from pathlib import Path

import pandas as pd
import pytest

from tunnelid.batch import BATCH_COLUMNS, read_jobs, run_batch
from tunnelid.batch.executors import SerialExecutor
from tunnelid.cli.main import main
from tunnelid.errors import InputError


@pytest.fixture()
def inputs(tmp_path, repo_root):
    """Copies of two sample inputs (so a test may change them) and a job list of three jobs."""
    shutil.copytree(repo_root / "sample_data" / "flat_plate_forced", tmp_path / "plate")
    shutil.copy(repo_root / "sample_data" / "derivatives" / "flat_plate_coarse.csv", tmp_path / "coarse.csv")
    structure = repo_root / "sample_data" / "structures" / "iabse_storebaelt.toml"
    jobs = tmp_path / "jobs.csv"
    jobs.write_text(
        "job,command,input,options\n"
        "plate,fit flutter,plate,--no-figure --harmonics 2\n"
        f"stability,flutter,coarse.csv,--structure {structure} --no-figure --speeds 10:60:11\n"
        "wrong,fit static,plate,\n"                         # a forced campaign has no static runs
    )
    return tmp_path, jobs, structure


def _files(folder: Path) -> dict:
    """Every file's bytes; metadata.json without its creation time and command line (the output
    path in it differs between the batch and the serial run)."""
    out = {}
    for path in sorted(folder.iterdir()):
        if path.name == "metadata.json":
            document = json.loads(path.read_text())
            document.pop("created_utc")
            document.pop("command_line", None)
            out[path.name] = document
        else:
            out[path.name] = path.read_bytes()
    return out


@pytest.mark.slow  # a local cluster of two processes: ~15 s on a quiet 2-core machine
def test_mixed_batch_on_two_workers_equals_the_serial_commands_and_keeps_a_failure_to_its_job(
        inputs, fast_semi_platform, sea_state_table):
    tmp, jobs_csv, structure = inputs
    jobs_csv.write_text(jobs_csv.read_text()
                        + f"seas,simulate floater,{fast_semi_platform},--sea-states {sea_state_table} -q\n")
    jobs = read_jobs(jobs_csv)
    good = [jobs[0], jobs[1], jobs[3]]
    for job in good:  # the serial commands (the sea states serially too: no second cluster)
        assert main(job.argv(tmp / "serial" / job.name) + (["--workers", "0"] if job.name == "seas" else [])) == 0
    # two worker processes of one thread, reached as a running scheduler (--scheduler ADDRESS)
    from dask.distributed import LocalCluster

    with LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None) as cluster:
        status = main(["batch", str(jobs_csv), "-o", str(tmp / "batch"), "--scheduler", cluster.scheduler_address,
                       "-q"])
    assert status == 1                                                  # some failed
    table = pd.read_csv(tmp / "batch" / "batch.csv", keep_default_na=False)
    assert list(zip(table["job"], table["status"])) == [("plate", "ok"), ("stability", "ok"), ("wrong", "failed"),
                                                         ("seas", "ok")]
    assert "no static runs" in table["message"][2] and table["message"][0] == ""
    for job in good:
        assert _files(tmp / "batch" / job.name) == _files(tmp / "serial" / job.name)
    assert not (tmp / "batch" / "wrong").exists()
    assert len(pd.read_csv(tmp / "batch" / "seas" / "statistics.csv")) == 14
    assert tuple(table.columns) == BATCH_COLUMNS


class _InterruptedAfter(SerialExecutor):
    """Runs ``n`` jobs, then stops as a killed batch would."""

    def __init__(self, n):
        self.n = n

    def map_unordered(self, function, items):
        for index, result in super().map_unordered(function, items):
            yield index, result
            if index + 1 == self.n:
                raise KeyboardInterrupt


def test_an_interrupted_batch_resumes_and_a_changed_input_or_lost_output_reruns(inputs):
    tmp, jobs_csv, _ = inputs
    jobs = read_jobs(jobs_csv)
    out = tmp / "out"
    with pytest.raises(KeyboardInterrupt):
        run_batch(jobs, out, _InterruptedAfter(1))
    assert list(pd.read_csv(out / "batch.csv")["job"]) == ["plate"]   # the table so far survives the kill
    first = (out / "plate" / "flutter_derivatives.csv").stat().st_mtime_ns
    resumed = run_batch(jobs, out, SerialExecutor())
    assert [o.status for o in resumed] == ["skipped", "ok", "failed"]     # the finished job is not redone
    assert (out / "plate" / "flutter_derivatives.csv").stat().st_mtime_ns == first
    again = run_batch(jobs, out, SerialExecutor())
    assert [o.status for o in again] == ["skipped", "skipped", "failed"]
    shutil.rmtree(out / "stability")                                    # a lost output is rebuilt
    runs = tmp / "plate" / "runs.csv"                                   # a changed input reruns its job
    runs.write_text(runs.read_text() + "\n")
    assert [o.status for o in run_batch(jobs, out, SerialExecutor())] == ["ok", "ok", "failed"]
    changed = jobs_csv.read_text().replace("--harmonics 2", "--harmonics 3")   # so does a changed option
    jobs_csv.write_text(changed)
    assert [o.status for o in run_batch(read_jobs(jobs_csv), out, SerialExecutor())][:2] == ["ok", "skipped"]


@pytest.mark.parametrize("text, message", [
    ("job,command\nx,fit flutter\n", "missing column 'input'"),
    ("job,command,input\na,fit flutter,p\na,fit static,p\n", "column 'job', line 3"),
    ("job,command,input\na,fit fluter,p\n", "line 2"),
    ("job,command,input,options\na,fit flutter,p,--harmonix 2\n", "unrecognized arguments"),
    ("job,command,input,options\na,fit flutter,p,-o elsewhere\n", "must not set -o"),
    ("job,command,input\n../a,fit flutter,p\n", "not a folder name"),
])
def test_a_bad_job_list_is_one_line_naming_the_line_and_exit_status_2(tmp_path, text, message, capsys):
    jobs = tmp_path / "jobs.csv"
    jobs.write_text(text)
    with pytest.raises(InputError, match=message):
        read_jobs(jobs)
    assert main(["batch", str(jobs), "-o", str(tmp_path / "out"), "--workers", "0"]) == 2
    error = capsys.readouterr().err.strip()
    assert error.startswith("tunnelid: error:") and "jobs.csv" in error and "\n" not in error
    assert not (tmp_path / "out").exists()


def test_several_campaigns_to_one_command_are_one_job_each(inputs, capsys):
    tmp, _, _ = inputs
    shutil.copytree(tmp / "plate", tmp / "plate_b")
    assert main(["fit", "flutter", str(tmp / "plate"), str(tmp / "plate_b"), "--no-figure", "-o",
                 str(tmp / "many")]) == 0
    assert main(["fit", "flutter", str(tmp / "plate"), "--no-figure", "-o", str(tmp / "one")]) == 0
    assert _files(tmp / "many" / "plate")["flutter_derivatives.csv"] == _files(tmp / "one")["flutter_derivatives.csv"]
    assert (tmp / "many" / "plate_b" / "flutter_derivatives.csv").is_file()
    assert list(pd.read_csv(tmp / "many" / "batch.csv")["status"]) == ["ok", "ok"]
