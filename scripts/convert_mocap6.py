#!/usr/bin/env python3
"""Convert bnpy's mocap6 files to the project's CSV layout (docs/data.md).

Usage: python3 scripts/convert_mocap6.py [SRC_DIR] [OUT_FILE]
  SRC_DIR  default ../shared/data/mocap6, else ../../shared/data/mocap6 (from a
           worktree): bnpy's bnpy/datasets/mocap6/
  OUT_FILE default experiments/data/mocap6/mocap6.csv

Reads sensor_data_per_tstep.csv, actions_per_tstep.csv and metadata_per_seq.csv
and writes one row per frame: `demo,t,<12 channels>,segment,skill` where
  demo    = the CMU trial of the sequence (metadata's file_name, e.g. 13_29),
  t       = tstep_id / 10 in seconds (10 frames per second), one decimal,
  channels are copied character for character from the sensor file,
  segment = index of the contiguous run of one action within the sequence,
  skill   = the action's id in SKILLS below (alphabetical order).
Python 3 standard library only; the output is byte-for-byte reproducible.
"""

import csv
import sys
from pathlib import Path

# Exercise name -> skill id (alphabetical; documented in docs/data.md).
SKILLS = [
    "ArmCircle",
    "Box",
    "Jog",
    "JumpJack",
    "KneeRaise",
    "SideBend",
    "SideReach",
    "Squat",
    "ToeTouchOneHand",
    "ToeTouchTwoHands",
    "Twist",
    "UpDown",
]


def rows(path):
    with open(path, newline="") as f:
        return list(csv.reader(f))


def convert(src, out):
    sensor = rows(src / "sensor_data_per_tstep.csv")
    actions = rows(src / "actions_per_tstep.csv")
    meta = rows(src / "metadata_per_seq.csv")
    assert sensor[0][:2] == ["seq_id", "tstep_id"], sensor[0]
    assert actions[0] == ["seq_id", "tstep_id", "action_name"], actions[0]
    assert meta[0][:4] == ["seq_id", "subj_uid", "trial_id", "file_name"], meta[0]
    names = {r[0]: r[3] for r in meta[1:]}
    assert len(sensor) == len(actions), "sensor and action files differ in rows"
    lines = ["demo,t," + ",".join(sensor[0][2:]) + ",segment,skill"]
    prev = None
    for s, a in zip(sensor[1:], actions[1:]):
        assert s[:2] == a[:2], f"frame {s[:2]} vs {a[:2]}"
        seq, step, action = a[0], int(a[1]), a[2]
        if prev is None or prev[0] != seq:
            assert step == 0, f"sequence {seq} starts at frame {step}"
            segment = 0
        else:
            assert step == prev[1] + 1, f"sequence {seq} skips frame {step}"
            if action != prev[2]:
                segment += 1
        prev = (seq, step, action)
        t = f"{step / 10:.1f}"
        lines.append(",".join([names[seq], t] + s[2:] + [str(segment), str(SKILLS.index(action))]))
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text("\n".join(lines) + "\n")
    return len(lines) - 1


if __name__ == "__main__":
    if len(sys.argv) > 1:
        src = Path(sys.argv[1])
    else:
        src = next(
            (p for p in map(Path, ["../shared/data/mocap6", "../../shared/data/mocap6"]) if p.is_dir()),
            Path("../shared/data/mocap6"),
        )
    out = Path(sys.argv[2] if len(sys.argv) > 2 else "experiments/data/mocap6/mocap6.csv")
    print(f"{convert(src, out)} frames written to {out}")
