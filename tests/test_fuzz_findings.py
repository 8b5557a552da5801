"""What the Python fuzz targets found (issue 16), each pinned as a minimal reproducer that
fails today (strict xfail), so that it flips once fixed."""

from __future__ import annotations

import pytest

import safeplan as sp


@pytest.mark.xfail(
    strict=True,
    reason="found by fuzzing (issue 16 follow-up): a URDF text that does not start with '<' "
    "is taken for a file name, and a long one raises OSError (File name too long)",
)
def test_a_long_urdf_text_that_is_no_file_name_raises_a_model_error():
    with pytest.raises(sp.ModelError):
        sp.robots.from_urdf("x" * 300, "base", "tip")
