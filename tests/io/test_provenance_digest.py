"""Input digests: BLAKE3 by name, old SHA-256 metadata still verified."""

import hashlib

import pytest

from tunnelid.io.provenance import describe_inputs, file_digest, verify_digest

# BLAKE3 of the empty input: the reference test vector of the BLAKE3 specification
# (github.com/BLAKE3-team/BLAKE3, test_vectors.json, input_len 0, "hash" first 32 bytes)
EMPTY_BLAKE3 = "af1349b9f5f9a1a6a0404dea36dcc9499bcb25c9adc112b7cc9a93cae41f3262"


def test_blake3_of_the_empty_file_is_the_specification_vector(tmp_path):
    path = tmp_path / "empty.bin"
    path.write_bytes(b"")
    assert file_digest(path) == "blake3:" + EMPTY_BLAKE3


def test_chunked_digest_equals_one_shot_digest_across_chunk_boundaries(tmp_path):
    from blake3 import blake3

    data = bytes(range(256)) * (40_000)  # 10 MB: more than one 8 MiB read
    path = tmp_path / "big.bin"
    path.write_bytes(data)
    assert file_digest(path) == "blake3:" + blake3(data).hexdigest()
    assert file_digest(path, "sha256") == "sha256:" + hashlib.sha256(data).hexdigest()
    with pytest.raises(ValueError, match="md5"):
        file_digest(path, "md5")


def test_verify_reads_new_and_old_metadata_and_sees_a_change(tmp_path):
    path = tmp_path / "run.csv"
    path.write_text("time,lift\n0,1\n")
    (new,) = describe_inputs([path], root=tmp_path)
    assert new.path == "run.csv" and new.algorithm == "blake3"
    old = {"path": "run.csv", "sha256": hashlib.sha256(path.read_bytes()).hexdigest()}
    assert verify_digest(path, {"digest": new.digest})
    assert verify_digest(path, old)
    path.write_text("time,lift\n0,2\n")
    assert not verify_digest(path, {"digest": new.digest})
    assert not verify_digest(path, old)
    assert not verify_digest(tmp_path / "missing.csv", old)
    assert not verify_digest(path, {"digest": "md5:00"})


def test_a_parquet_file_read_for_a_reduction_is_described_by_the_digest_of_the_bytes_read(tmp_path):
    import os

    import numpy as np
    import pandas as pd

    from tunnelid.io.campaign import read_raw_columns

    path = tmp_path / "run.parquet"
    pd.DataFrame({"time": np.arange(5.0), "lift": np.ones(5)}).to_parquet(path)
    values = read_raw_columns(path, ["lift"])
    np.testing.assert_array_equal(values["lift"], np.ones(5))
    (entry,) = describe_inputs([path])
    assert entry.digest == file_digest(path)
    # a file rewritten after it was read is hashed again, not described by the old bytes
    pd.DataFrame({"time": np.arange(5.0), "lift": np.zeros(5)}).to_parquet(path)
    os.utime(path, ns=(1, 1))
    (again,) = describe_inputs([path])
    assert again.digest == file_digest(path) != entry.digest
