"""The demo runs end to end and its page is whole: every image it references exists and decodes,
the tables are filled, every result has its verdict, the GIFs animate; optionally, headless
Chromium renders it all."""

from __future__ import annotations

import re
import subprocess
from pathlib import Path

import imageio.v2 as imageio
import pytest

from safeplan.cli import demo

CHROMIUM = Path("/usr/bin/chromium")
PLAN_ROWS = (
    "planar_sum", "planar_product", "puma_safe", "puma_best_first", "puma_backwards",
    "puma_forward_only",
)  # fmt: skip
EXPERIMENT_ROWS = ("PP-PF", "PP-S", "RR-PF", "RR-S")
#: Segments per task in examples/scenes/crs_pp.toml and crs_rr.toml.
SEGMENTS = {"PP": 3, "RR": 2}
MATCH_TABLES = ("fig7", "fig9", "fig10", "experiments", "trajectories", "command")


@pytest.fixture(scope="module")
def demo_dir(tmp_path_factory) -> Path:
    out = tmp_path_factory.mktemp("demo")
    assert demo.main(["--out", str(out)]) == 0
    return out


def _images(html: str) -> list[str]:
    return re.findall(r'<img src="([^"]+)"', html)


def test_demo_writes_index_html(demo_dir):
    assert (demo_dir / "index.html").is_file()


def test_every_referenced_image_exists_and_decodes(demo_dir):
    srcs = _images((demo_dir / "index.html").read_text())
    assert srcs
    for src in srcs:
        frame = imageio.imread(demo_dir / src)
        assert frame.ndim == 3 and frame.shape[0] > 10 and frame.shape[1] > 10, src


def _table(html: str, table_id: str) -> str:
    return re.search(rf'<table id="{table_id}">(.*?)</table>', html, re.S).group(1)


def test_tables_have_a_row_per_plan_and_speed(demo_dir):
    html = (demo_dir / "index.html").read_text()
    for key in PLAN_ROWS + EXPERIMENT_ROWS:
        assert f'<td class="l">{key}</td>' in html, key
    for table_id in ("speeds", "speeds-equal-peaks"):
        assert _table(html, table_id).count("<tr>") == 1 + 6, table_id


def test_every_result_says_whether_it_matches_the_paper(demo_dir):
    html = (demo_dir / "index.html").read_text()
    for name in MATCH_TABLES:
        rows = _table(html, f"{name}-matches")
        verdicts = re.findall(r'<td class="l[^"]*">(yes|no|n/a)</td></tr>', rows)
        assert verdicts and len(verdicts) == rows.count("<tr>") - 1, name


def test_each_of_the_twelve_trajectories_is_exported_one_file_per_segment(demo_dir):
    folders = sorted((demo_dir / "trajectories").iterdir())
    assert len(folders) == 12
    for folder in folders:
        n = SEGMENTS[folder.name[:2]]
        assert len(list(folder.glob("segment*.csv"))) == n, folder.name
        assert len(list(folder.glob("segment*.json"))) == n, folder.name


def test_gifs_decode_with_more_than_one_frame(demo_dir):
    gifs = [s for s in _images((demo_dir / "index.html").read_text()) if s.endswith(".gif")]
    assert len(gifs) == len(PLAN_ROWS + EXPERIMENT_ROWS)
    for gif in gifs:
        assert len(imageio.mimread(demo_dir / gif)) > 1, gif


def test_headless_chromium_renders_every_image_and_the_tables(demo_dir, tmp_path):
    if not CHROMIUM.exists():
        pytest.skip(f"{CHROMIUM} is not installed; the lead decides whether CI gets it")
    cmd = [
        str(CHROMIUM), "--headless", "--no-sandbox", "--disable-gpu",
        "--disable-background-networking", "--no-first-run",
        f"--user-data-dir={tmp_path / 'profile'}", "--dump-dom",
        (demo_dir / "index.html").as_uri(),
    ]  # fmt: skip
    dom = subprocess.run(cmd, capture_output=True, text=True, timeout=120, check=True).stdout
    assert sorted(_images(dom)) == sorted(_images((demo_dir / "index.html").read_text()))
    for key in PLAN_ROWS + EXPERIMENT_ROWS:
        assert key in dom


def test_every_plan_embeds_a_3d_viewer_page_that_exists(demo_dir):
    html = (demo_dir / "index.html").read_text()
    frames = re.findall(r'<iframe src="([^"]+)"', html)
    assert len(frames) == len(PLAN_ROWS + EXPERIMENT_ROWS)
    for src in frames:
        page = (demo_dir / src).read_text()
        assert page.lstrip().lower().startswith("<!doctype html>"), src
        assert 'src="http' not in page and 'href="http' not in page, src


def test_the_iso_section_times_each_safe_plan_with_and_without_the_limit(demo_dir):
    import json

    d = json.loads((demo_dir / "iso.json").read_text())
    rows = d["timing"]
    assert {(r["plan"], r["k"], r["speed limit"]) for r in rows} == {
        (p, k, lim)
        for p in ("puma_safe", "PP-S", "RR-S")
        for k in (0.1, 0.5, 1.0)
        for lim in ("joint limits only", "iso_ts_15066")
    }
    for r in rows:
        if r["speed limit"] == "iso_ts_15066":
            assert r["min ISO margin [m/s]"] >= -1e-9
    assert {r["plan"] for r in d["criterion"]} == {"puma_safe", "PP-S", "RR-S"}
    assert "iso-timing" in (demo_dir / "index.html").read_text()
