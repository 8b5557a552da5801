"""Person motion as input: COCO-17 keypoint streams over time (CSV or JSON), the body
primitives the safety module reads each control step, and scripted motions with seeded
variations.

A stream holds ``t`` (T,) [s], strictly increasing, ``keypoints`` (T, 17, 3) [m] in the
world frame (COCO-17 order, ``safeplan.human.COCO17``) and ``confidence`` (T, 17) in [0, 1].

Policy for bad keypoints (ours): a keypoint whose confidence is below ``min_confidence``
(0.3) or that is NaN is *missing*. A missing keypoint is filled from the nearest earlier
frame where it was present, if that frame is at most ``max_gap`` (0.2 s) older; otherwise
the frame is *unusable*. An unusable frame counts as no data: the person is then as stale
as the last usable frame, and :meth:`KeypointStream.stale` turns true once the newest usable
frame is older than ``stale_after`` (0.2 s, ours), which the safety module answers with a
protective stop. Timestamps that do not increase strictly, or infinite values, are refused
(``InputError``): they are a broken file, not a noisy tracker.

Fast body primitives: :func:`body_primitives` computes the same 12 capsules and 2 boxes as
``Human.from_keypoints(...).regions`` (checked in the tests), vectorized over frames, in
plain numpy arrays: building a ``Human`` costs ~2 ms, too much at 100 Hz. A ``Human`` is
built only where the planner needs one (replanning).
"""

from __future__ import annotations

import csv
import io
import json
import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from .. import human as H
from ..errors import InputError, invalid
from ..human import COCO17, REGIONS, Human

__all__ = [
    "MOTIONS",
    "BodyPrimitives",
    "KeypointStream",
    "body_primitives",
    "keypoints_of",
    "read_motion",
    "scripted_motion",
]

#: Keypoints below this confidence are missing (ours).
MIN_CONFIDENCE = 0.3
#: Longest a missing keypoint is held from an earlier frame [s] (ours).
MAX_GAP = 0.2
#: Data older than this means stop [s] (ours: 20 control periods, ~6 frames at 30 Hz).
STALE_AFTER = 0.2

_CAPSULES = [r for r in REGIONS if r not in ("head", "torso", "pelvis")]
_IDX = {n: i for i, n in enumerate(COCO17)}


@dataclass
class BodyPrimitives:
    """One person's regions per frame: ``capsules`` (T, 13, 7) as a, b, radius (the head is a
    capsule of zero length), ``capsule_regions`` their region names; ``boxes`` (T, 2, 15) as
    centre, half sizes, rotation (row-major, box_from_world^T); ``box_regions``; ``com``
    (T, 3) the centre of mass [m]."""

    capsules: np.ndarray
    capsule_regions: list[str]
    boxes: np.ndarray
    box_regions: list[str]
    com: np.ndarray

    def frame(self, i: int) -> BodyPrimitives:
        return BodyPrimitives(
            self.capsules[i : i + 1],
            self.capsule_regions,
            self.boxes[i : i + 1],
            self.box_regions,
            self.com[i : i + 1],
        )


def _unit(v):
    return v / np.maximum(np.linalg.norm(v, axis=-1, keepdims=True), 1e-12)


def body_primitives(keypoints, height: float | None = None) -> BodyPrimitives:
    """The regions of ``Human.from_keypoints`` for (T, 17, 3) keypoints, vectorized."""
    kp = np.asarray(keypoints, dtype=float)
    if kp.ndim == 2:
        kp = kp[None]
    g = {n: kp[:, i] for n, i in _IDX.items()}
    mid_sh = (g["left_shoulder"] + g["right_shoulder"]) / 2
    mid_hip = (g["left_hip"] + g["right_hip"]) / 2
    trunk = np.linalg.norm(mid_sh - mid_hip, axis=-1)
    h = np.full(len(kp), height) if height else trunk / (H.SHOULDER_HEIGHT - H.HIP_HEIGHT)
    up = _unit(mid_sh - mid_hip)
    head = (g["left_ear"] + g["right_ear"]) / 2
    half = ((1.0 - H.CHIN_HEIGHT) * h / 2)[:, None]
    chin, head_top = head - up * half, head + up * half
    s = (h / H.REFERENCE_HEIGHT)[:, None]
    caps, names = [], []

    def cap(name, a, b, r):
        caps.append(np.concatenate([a, b, r * s], axis=-1))
        names.append(name)

    head_c = (chin + head_top) / 2
    cap("head", head_c, head_c, H.RADIUS["head"])
    cap("neck", mid_sh, chin, H.RADIUS["neck"])
    hand_len = (H.HAND_REACH * H.HAND * h)[:, None]
    for side in ("right", "left"):
        sh, el, wr = g[f"{side}_shoulder"], g[f"{side}_elbow"], g[f"{side}_wrist"]
        d = _unit(wr - el)
        margin = np.minimum(H.HAND_MARGIN, 0.5 * np.linalg.norm(wr - el, axis=-1))[:, None]
        cap(f"{side}_upper_arm", sh, el, H.RADIUS["upper_arm"])
        cap(f"{side}_forearm", el, wr - d * margin, H.RADIUS["forearm"])
        cap(f"{side}_hand", wr - d * margin, wr + d * hand_len, H.RADIUS["hand"])
        cap(f"{side}_thigh", g[f"{side}_hip"], g[f"{side}_knee"], H.RADIUS["thigh"])
        cap(f"{side}_lower_leg", g[f"{side}_knee"], g[f"{side}_ankle"], H.RADIUS["lower_leg"])
    boxes = _trunk_boxes(g, up, mid_sh, mid_hip, trunk, h)
    com = _com(g, head_top, mid_sh, mid_hip, up, h)
    return BodyPrimitives(np.stack(caps, 1), names, boxes, ["torso", "pelvis"], com)


def _trunk_boxes(g, up, mid_sh, mid_hip, trunk, h) -> np.ndarray:
    left = g["left_shoulder"] - g["right_shoulder"]
    left = _unit(left - up * np.sum(left * up, -1, keepdims=True))
    forward = np.cross(left, up)
    rot = np.stack([forward, left, up], axis=-1)  # columns, as Human._trunk_boxes
    waist = (
        mid_hip
        + up
        * (trunk * (H.WAIST_HEIGHT - H.HIP_HEIGHT) / (H.SHOULDER_HEIGHT - H.HIP_HEIGHT))[:, None]
    )
    depth = H.TRUNK_DEPTH * h / H.REFERENCE_HEIGHT
    shoulder_w = np.linalg.norm(g["left_shoulder"] - g["right_shoulder"], axis=-1)
    torso_h = np.linalg.norm(mid_sh - waist, axis=-1)
    bottom = mid_hip - up * (0.5 * H.RADIUS["thigh"] * h / H.REFERENCE_HEIGHT)[:, None]
    pelvis_h = np.linalg.norm(waist - bottom, axis=-1)
    flat = rot.reshape(len(h), 9)
    torso = np.concatenate(
        [(mid_sh + waist) / 2, np.stack([depth, shoulder_w, torso_h], -1) / 2, flat], -1
    )
    pelvis = np.concatenate(
        [(waist + bottom) / 2, np.stack([depth, H.HIP_WIDTH * h, pelvis_h], -1) / 2, flat], -1
    )
    return np.stack([torso, pelvis], 1)


def _com(g, head_top, mid_sh, mid_hip, up, h) -> np.ndarray:
    """de Leva's segment CoMs weighted by mass fractions, as ``Human.segment_masses``."""
    mf, cf = H.MASS_FRACTION, H.COM_FRACTION
    along = lambda a, b, key: a + cf[key] * (b - a)  # noqa: E731
    total = mf["head"] * along(head_top, mid_sh, "head") + mf["trunk"] * along(
        mid_sh, mid_hip, "trunk"
    )
    weight = mf["head"] + mf["trunk"]
    left = _unit(g["left_shoulder"] - g["right_shoulder"])
    forward = np.cross(left, up)
    for s in ("right", "left"):
        sh, el, wr = g[f"{s}_shoulder"], g[f"{s}_elbow"], g[f"{s}_wrist"]
        hand = wr + _unit(wr - el) * (0.5 * H.HAND_REACH * H.HAND * h)[:, None]
        parts = [
            (mf["upper_arm"], along(sh, el, "upper_arm")),
            (mf["forearm"], along(el, wr, "forearm")),
            (mf["hand"], hand),
            (mf["thigh"], along(g[f"{s}_hip"], g[f"{s}_knee"], "thigh")),
            (mf["shank"], along(g[f"{s}_knee"], g[f"{s}_ankle"], "shank")),
            (mf["foot"], g[f"{s}_ankle"] + forward * (H.FOOT_COM_FORWARD * h)[:, None]),
        ]
        for m, c in parts:
            total = total + m * c
            weight += m
    return total / weight


def keypoints_of(human: Human) -> np.ndarray:
    """COCO-17 keypoints (17, 3) [m] of a ``Human`` whose ``from_keypoints`` gives the same
    body (face points: the ears beside the head centre, eyes and nose in front, ours)."""
    j = human._joints
    head = (j["chin"] + j["head_top"]) / 2
    left = j["left_dir"]
    forward = np.cross(left, j["up"])
    r = H.RADIUS["head"] * human.height / H.REFERENCE_HEIGHT
    pts = {
        "nose": head + forward * r,
        "left_eye": head + forward * 0.8 * r + left * 0.3 * r,
        "right_eye": head + forward * 0.8 * r - left * 0.3 * r,
        "left_ear": head + left * r,
        "right_ear": head - left * r,
    }
    for side in ("right", "left"):
        for part in ("shoulder", "elbow", "wrist", "hip", "knee", "ankle"):
            pts[f"{side}_{part}"] = j[f"{side}_{part}"]
    return np.array([pts[n] for n in COCO17], dtype=float)


# ----- streams ------------------------------------------------------------------------------


class KeypointStream:
    """Keypoints over time, validated, with missing keypoints filled by the policy above.

    ``usable`` (T,) marks frames with all 17 keypoints present (after filling)."""

    def __init__(
        self,
        t,
        keypoints,
        confidence=None,
        *,
        height: float | None = None,
        min_confidence: float = MIN_CONFIDENCE,
        max_gap: float = MAX_GAP,
        stale_after: float = STALE_AFTER,
        name: str = "motion",
    ):
        t = np.asarray(t, dtype=float)
        kp = np.array(keypoints, dtype=float)
        if t.ndim != 1 or len(t) == 0 or kp.shape != (len(t), 17, 3):
            raise invalid(InputError, f"{name}.keypoints", kp.shape, f"expected ({len(t)}, 17, 3)")
        conf = np.ones((len(t), 17)) if confidence is None else np.array(confidence, dtype=float)
        if conf.shape != (len(t), 17):
            raise invalid(InputError, f"{name}.confidence", conf.shape, f"expected ({len(t)}, 17)")
        if not np.isfinite(t).all():
            raise invalid(
                InputError, f"{name}.t", t[~np.isfinite(t)][0], "timestamps must be finite"
            )
        steps = np.diff(t)
        if (steps <= 0).any():
            k = int(np.argmax(steps <= 0)) + 1
            raise invalid(
                InputError,
                f"{name}.t[{k}]",
                float(t[k]),
                f"timestamps must increase (t[{k - 1}] = {t[k - 1]:g})",
            )
        if np.isinf(kp).any() or np.isinf(conf).any():
            raise invalid(
                InputError,
                f"{name}.keypoints",
                "inf",
                "infinite values: NaN marks a missing keypoint",
            )
        self.t, self.height, self.stale_after, self.name = t, height, float(stale_after), name
        present = np.isfinite(kp).all(-1) & (np.nan_to_num(conf, nan=0.0) >= min_confidence)
        self.keypoints, self.usable = self._fill(kp, present, float(max_gap))
        good = np.flatnonzero(self.usable)
        self._good_t = t[good]
        self.primitives = (
            body_primitives(np.nan_to_num(self.keypoints[good]), height) if len(good) else None
        )

    def _fill(self, kp, present, max_gap):
        out = kp.copy()
        out[~present] = np.nan
        last_t = np.full(17, -np.inf)
        last = np.full((17, 3), np.nan)
        for i, ti in enumerate(self.t):
            have = present[i]
            last[have], last_t[have] = out[i, have], ti
            hold = ~have & (ti - last_t <= max_gap)
            out[i, hold] = last[hold]
        return out, np.isfinite(out).all(axis=(1, 2))

    @property
    def duration(self) -> float:
        return float(self.t[-1] - self.t[0])

    def age(self, t: float) -> float:
        """How old the newest usable frame at time ``t`` is [s] (inf before the first)."""
        k = np.searchsorted(self._good_t, t, side="right")
        return math.inf if k == 0 else float(t - self._good_t[k - 1])

    def stale(self, t: float) -> bool:
        return self.age(t) > self.stale_after

    def at(self, times) -> tuple[BodyPrimitives, np.ndarray]:
        """Primitives at ``times`` (N,), linear between usable frames, held after the last
        (with ``stale`` telling), and a (N,) bool of stale samples."""
        times = np.atleast_1d(np.asarray(times, dtype=float))
        p = self.primitives
        if p is None:
            raise invalid(InputError, self.name, "no usable frame", "every frame misses keypoints")
        gt = self._good_t
        k = np.clip(np.searchsorted(gt, times, side="right") - 1, 0, len(gt) - 1)
        k1 = np.minimum(k + 1, len(gt) - 1)
        span = np.where(k1 > k, gt[k1] - gt[k], 1.0)
        w = np.clip((times - gt[k]) / span, 0.0, 1.0)

        def lerp(a):
            ww = w.reshape((-1,) + (1,) * (a.ndim - 1))
            return a[k] * (1 - ww) + a[k1] * ww

        out = BodyPrimitives(
            lerp(p.capsules), p.capsule_regions, lerp(p.boxes), p.box_regions, lerp(p.com)
        )
        stale = np.array([self.stale(x) for x in times])
        return out, stale

    def human_at(self, t: float, name: str = "person") -> Human:
        """The person at time ``t`` as a ``Human`` (for the planner): the nearest usable frame."""
        k = int(
            np.clip(np.searchsorted(self._good_t, t, side="right") - 1, 0, len(self._good_t) - 1)
        )
        i = int(np.flatnonzero(self.usable)[k])
        return Human.from_keypoints(self.keypoints[i], height=self.height, name=name)

    # ----- files ------------------------------------------------------------------------------

    def to_csv_text(self) -> str:
        """One row per frame: t, then x, y, z, confidence per keypoint (``nose_x`` ...)."""
        buf = io.StringIO()
        w = csv.writer(buf, lineterminator="\n")
        w.writerow(["t"] + [f"{n}_{c}" for n in COCO17 for c in ("x", "y", "z", "c")])
        conf = np.where(self.usable[:, None], 1.0, 0.0) * np.isfinite(self.keypoints).all(-1)
        for i, ti in enumerate(self.t):
            row = [repr(float(ti))]
            for j in range(17):
                row += [repr(float(x)) for x in self.keypoints[i, j]] + [repr(float(conf[i, j]))]
            w.writerow(row)
        return buf.getvalue()

    def to_json_dict(self) -> dict:
        """``{"frames": [{"t": s, "keypoints": {name: [x, y, z, c]}}]}``."""
        frames = []
        for i, ti in enumerate(self.t):
            kps = {
                n: [float(x) for x in self.keypoints[i, j]] + [1.0] for j, n in enumerate(COCO17)
            }
            frames.append({"t": float(ti), "keypoints": kps})
        return {"frames": frames}


def _number(text: str, where: str) -> float:
    try:
        return float(text) if text.strip() != "" else math.nan
    except ValueError:
        raise invalid(InputError, where, text, "expected a number") from None


def read_motion(path, **options) -> KeypointStream:
    """A keypoint stream from a ``.csv`` (columns ``t`` and ``NAME_x, NAME_y, NAME_z,
    NAME_c`` per COCO-17 keypoint; an empty cell is NaN; ``NAME_c`` optional, 1 when absent)
    or a ``.json`` file (``{"frames": [{"t": ..., "keypoints": {NAME: [x, y, z, c]}}]}`` or
    ``{NAME: [x, y, z]}``, or a 17-row list in COCO-17 order)."""
    path = Path(path)
    text = path.read_text()
    name = str(path)
    if path.suffix.lower() == ".json":
        return _from_json(json.loads(text), name, options)
    rows = list(csv.DictReader(io.StringIO(text)))
    if not rows or "t" not in rows[0]:
        raise invalid(
            InputError,
            name,
            "header",
            "expected a CSV with a 't' column and NAME_x, NAME_y, NAME_z[, NAME_c]",
        )
    missing = [f"{n}_{c}" for n in COCO17 for c in "xyz" if f"{n}_{c}" not in rows[0]]
    if missing:
        raise invalid(InputError, name, missing[:3], "missing columns")
    t = [_number(r["t"], f"{name}:{k + 2}.t") for k, r in enumerate(rows)]
    kp = [
        [[_number(r[f"{n}_{c}"], f"{name}:{k + 2}.{n}_{c}") for c in "xyz"] for n in COCO17]
        for k, r in enumerate(rows)
    ]
    conf = [
        [_number(r.get(f"{n}_c", "1") or "1", f"{name}:{k + 2}.{n}_c") for n in COCO17]
        for k, r in enumerate(rows)
    ]
    return KeypointStream(t, kp, conf, name=name, **options)


def _from_json(data, name, options) -> KeypointStream:
    frames = data.get("frames") if isinstance(data, dict) else None
    if not isinstance(frames, list) or not frames:
        raise invalid(
            InputError,
            name,
            type(data).__name__,
            "expected {'frames': [{'t': ..., 'keypoints': ...}]}",
        )
    t, kp, conf = [], [], []
    for k, f in enumerate(frames):
        pts = f.get("keypoints") if isinstance(f, dict) else None
        if isinstance(pts, dict):
            pts = [pts.get(n, [math.nan] * 3) for n in COCO17]
        if not isinstance(pts, list) or len(pts) != 17:
            raise invalid(
                InputError,
                f"{name}.frames[{k}].keypoints",
                type(pts).__name__,
                "expected 17 keypoints",
            )
        t.append(_number(str(f.get("t")), f"{name}.frames[{k}].t"))
        row = [[math.nan if v is None else float(v) for v in p] for p in pts]
        kp.append([r[:3] for r in row])
        conf.append([r[3] if len(r) > 3 else 1.0 for r in row])
    return KeypointStream(t, kp, conf, name=name, **options)


# ----- scripted motions -----------------------------------------------------------------------

#: The built-in motions (Sec. 2's "user suddenly moves closer to the robot", ours).
MOTIONS = ("reach", "lean_in", "walk_past", "stand_up", "withdraw")
#: Frame rate of scripted motions [Hz] (ours: a camera's 30 fps).
FRAME_RATE = 30.0


def _ease(x):
    """Minimum-jerk blend 0 -> 1 (10x^3 - 15x^4 + 6x^5)."""
    x = np.clip(x, 0.0, 1.0)
    return x**3 * (10 - 15 * x + 6 * x * x)


def scripted_motion(
    kind: str, human: Human, seed: int = 0, duration: float = 12.0, toward=(0.0, 0.0, 0.0)
) -> KeypointStream:
    """A seeded scripted motion of ``human`` (the scene's person) lasting ``duration`` [s].
    ``toward``: the robot point people move to (its base). The seed draws the onset (0.5 to
    4 s), the speed and the extent of each motion (ours; ranges in the code below). A reach,
    a lean and a withdrawn hand last 1 to 4 s and go back; a walk passes by (0.8 to 1.6 m/s,
    ISO 13855's 1.6 m/s at most, 1.5 to 2.5 m along a line 10 to 35 % nearer the robot,
    walked to from where the person is); standing up stays up."""
    if kind not in MOTIONS:
        raise invalid(InputError, "motion", kind, f"expected one of {list(MOTIONS)}")
    rng = np.random.default_rng(seed)
    base = keypoints_of(human)
    t = np.arange(0.0, duration + 1e-9, 1.0 / FRAME_RATE)
    onset = rng.uniform(0.5, 4.0)
    hold = rng.uniform(1.0, 4.0)  # how long a reach, a lean or a withdrawn hand lasts

    def there_and_back(span):
        """0 -> 1 over ``span`` from the onset, held ``hold``, then back to 0."""
        return _ease((t - onset) / span) - _ease((t - onset - span - hold) / span)

    toward = np.asarray(toward, float)
    to_robot = toward - human.com
    to_robot[2] = 0.0
    dist = float(np.linalg.norm(to_robot))
    dir_ = to_robot / max(dist, 1e-9)
    kp = np.repeat(base[None], len(t), 0)
    if kind == "reach":
        span = rng.uniform(0.6, 1.5)
        x = there_and_back(span)[:, None]
        side = "right" if rng.uniform() < 0.7 else "left"
        sh = base[_IDX[f"{side}_shoulder"]]
        aim = toward + np.array([0, 0, rng.uniform(-0.2, 0.3)])
        reach = (H.UPPER_ARM + H.FOREARM) * human.height * rng.uniform(0.8, 0.97)
        hand = sh + _unit(aim - sh) * reach
        elbow = sh + _unit(aim - sh) * H.UPPER_ARM * human.height
        for part, goal in (("wrist", hand), ("elbow", elbow)):
            i = _IDX[f"{side}_{part}"]
            kp[:, i] = base[i] * (1 - x) + goal * x
    elif kind == "lean_in":
        span, angle = rng.uniform(0.8, 1.6), math.radians(rng.uniform(20, 40))
        x = there_and_back(span)
        pivot = (base[_IDX["left_hip"]] + base[_IDX["right_hip"]]) / 2
        axis = np.cross(np.array([0, 0, 1.0]), dir_)
        upper = [i for n, i in _IDX.items() if not any(p in n for p in ("hip", "knee", "ankle"))]
        for k, xi in enumerate(x):
            R = _rotation(axis, angle * xi)
            kp[k, upper] = (base[upper] - pivot) @ R.T + pivot
    elif kind == "walk_past":
        speed = rng.uniform(0.8, 1.6)  # ISO 13855 walking speed 1.6 m/s at most
        side_dir = np.cross(np.array([0, 0, 1.0]), dir_)
        closer = rng.uniform(0.1, 0.35) * dist
        length = rng.uniform(1.5, 2.5)
        start = -side_dir * length / 2 + dir_ * closer
        # walked to, from where the person is (a jump there in one frame is no walk), then
        # the pass along the side, at ``speed`` throughout
        lead = float(np.linalg.norm(start)) / speed
        to_start = np.clip((t - onset) / lead, 0, 1)[:, None]
        pos = np.clip((t - onset - lead) * speed / length, 0, 1)[:, None]
        kp = kp + (start * to_start + side_dir * length * pos)[:, None, :]
    elif kind == "stand_up":
        span = rng.uniform(1.0, 2.0)
        x = _ease((t - onset) / span)[:, None, None]
        floor = human.com - np.array([0, 0, human.com[2] - (base[_IDX["left_ankle"], 2])])
        standing = Human.standing(floor + dir_ * rng.uniform(0.05, 0.25), dir_, human.height)
        kp = base[None] * (1 - x) + keypoints_of(standing)[None] * x
    else:  # withdraw: the held-out hand goes back to the side, then perhaps out again
        span = rng.uniform(0.3, 0.8)
        x = there_and_back(span)[:, None]
        rest = keypoints_of(Human.standing(human.com * 0, (1, 0, 0), human.height))
        for side in ("right", "left"):
            for part in ("elbow", "wrist"):
                i = _IDX[f"{side}_{part}"]
                drop = base[_IDX[f"{side}_shoulder"]] + (rest[i] - rest[_IDX[f"{side}_shoulder"]])
                drop = drop - dir_ * 0.05 * (part == "wrist")
                kp[:, i] = base[i] * (1 - x) + drop * x
    return KeypointStream(t, kp, height=human.height, name=f"{kind}[{seed}]")


def _rotation(axis, angle) -> np.ndarray:
    a = axis / np.linalg.norm(axis)
    K = np.array([[0, -a[2], a[1]], [a[2], 0, -a[0]], [-a[1], a[0], 0]])
    return np.eye(3) + math.sin(angle) * K + (1 - math.cos(angle)) * K @ K
