"""Writes the seed corpus of the Rust fuzz targets into fuzz/corpus/<target>/ (run once; the
output is committed). URDF seeds are the test suite's two-link arm and example-robot-data's
Panda and UR5 (BSD-3-Clause), each preceded by the line naming its base and tip links; the
structured targets get seeded pseudo-random bytes (SplitMix64, seed 16, issue 16)."""

import re
import sys
from pathlib import Path

HERE = Path(__file__).parent
TARGETS = ["model_builder", "sphere_tree", "distance_query", "planner_entry"]
CASES, LENGTH = 12, 192


def splitmix(state: int):
    while True:
        state = (state + 0x9E3779B97F4A7C15) % 2**64
        z = state
        z = ((z ^ (z >> 30)) * 0xBF58476D1CE4E5B9) % 2**64
        z = ((z ^ (z >> 27)) * 0x94D049BB133111EB) % 2**64
        yield z ^ (z >> 31)


def byte_seeds(out: Path, seed: int) -> None:
    gen = splitmix(seed)
    for k in range(CASES):
        data = b"".join(next(gen).to_bytes(8, "little") for _ in range(LENGTH // 8))
        (out / f"seed-{k:02d}").write_bytes(data)


def urdf_seeds(out: Path) -> None:
    sys.path.insert(0, str(HERE.parent / "tests"))
    from test_robot_models import URDF  # the suite's two-link arm with a fixed flange

    (out / "two-link").write_text("base tool\n" + URDF)
    bare = re.sub(r'<link name="tool">.*?</link>', "", URDF, flags=re.S)
    (out / "two-link-bare").write_text("base l2\n" + bare)
    (out / "not-well-formed").write_text("a a\n<robot name='x'><link name='a'>")
    from safeplan.robots import panda_urdf_path

    panda = panda_urdf_path()
    (out / "panda").write_text("panda_link0 panda_hand_tcp\n" + panda.read_text())
    ur5 = panda.parents[2] / "ur_description" / "urdf" / "ur5_robot.urdf"
    (out / "ur5").write_text("base_link tool0\n" + ur5.read_text())


def main() -> None:
    for i, target in enumerate(TARGETS):
        out = HERE / "corpus" / target
        out.mkdir(parents=True, exist_ok=True)
        byte_seeds(out, 16 + i)
    out = HERE / "corpus" / "urdf_parser"
    out.mkdir(parents=True, exist_ok=True)
    urdf_seeds(out)


if __name__ == "__main__":
    main()
