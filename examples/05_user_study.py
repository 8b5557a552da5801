"""Synthetic ratings analysed like Sec. 6.2: ANOVA with elimination of insignificant terms."""

import tempfile
from pathlib import Path

from safeplan.study.cli import main

out = Path(tempfile.mkdtemp())
main(["simulate", "--subjects", "36", "--seed", "2", "--out", str(out / "ratings.csv")])
main([str(out / "ratings.csv"), "--out", str(out / "study"), "--no-mixed"])
