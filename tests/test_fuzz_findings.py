"""What the Python fuzz targets found (issue 16), each pinned as a minimal reproducer."""

from __future__ import annotations

import pytest

import safeplan as sp


def test_a_long_urdf_text_that_is_no_file_name_raises_a_model_error():
    with pytest.raises(sp.ModelError):
        sp.robots.from_urdf("x" * 300, "base", "tip")
