"""Results to tidy tables and files (CSV, Parquet, JSON metadata).

A leaf of the layer graph: only pipelines, the command line and notebooks import it.
"""

from tunnelid.tables.output import StagedOutput, check_output_target, staged_output

__all__ = ["StagedOutput", "staged_output", "check_output_target"]
