"""Whole-or-nothing writes (the package's ``safeplan.atomic``, under the names the study
code uses): single files, strict JSON and whole output folders."""

from safeplan.atomic import folder as output_folder
from safeplan.atomic import write_bytes as write_bytes_atomic
from safeplan.atomic import write_json
from safeplan.atomic import write_text as write_text_atomic

__all__ = ["output_folder", "write_bytes_atomic", "write_json", "write_text_atomic"]
