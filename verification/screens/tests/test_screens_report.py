"""make_screens_report.py's refusals: runs of two builds, or of two run lengths within one part, must not
be merged into one report (exit 2); the inclined sweep file's seed axis is widened as asked, and a sweep
file without that axis is refused rather than run with its old seeds."""
import json
import os
import sys

import pytest

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))
import make_screens_report as msr  # noqa: E402


def summary(tmp_path, name, commit="abc1234", seconds=1.0, host="vm", scene="a.toml"):
    d = tmp_path / name
    d.mkdir()
    p = d / "summary.json"
    p.write_text(json.dumps({"simulated_seconds": seconds, "provenance": {
        "version": "0.1", "commit": commit, "build_type": "Release", "compiler": "GNU 12.2.0",
        "host": host, "started_utc": "2026-12-25T00:00:00Z", "command_line": name, "scene_file": scene}}))
    return str(p)


def test_one_build_accepts_per_run_fields_and_per_part_lengths(tmp_path):
    # host, start time, command line and scene file differ per run; lengths differ between parts only.
    parts = {"a": [summary(tmp_path, "a1", host="h1"), summary(tmp_path, "a2", host="h2", scene="b.toml")],
             "b": [summary(tmp_path, "b1", seconds=4.0), summary(tmp_path, "b2", seconds=4.0)]}
    desc, lengths = msr.one_build(parts)
    assert "commit abc1234" in desc
    assert lengths == {"a": 1.0, "b": 4.0}


def test_one_build_refuses_two_builds(tmp_path):
    parts = {"a": [summary(tmp_path, "a1")], "b": [summary(tmp_path, "b1", commit="def5678", seconds=4.0)]}
    with pytest.raises(SystemExit) as e:
        msr.one_build(parts)
    assert e.value.code == 2


def test_one_build_refuses_two_lengths_in_one_part(tmp_path):
    # 1 s against 1.001 s: beyond the rounding to 1e-4 s that absorbs the last step's landing.
    parts = {"a": [summary(tmp_path, "a1"), summary(tmp_path, "a2", seconds=1.001)]}
    with pytest.raises(SystemExit) as e:
        msr.one_build(parts)
    assert e.value.code == 2


def test_inclined_sweep_file_widens_the_seed_axis(tmp_path):
    path = msr.inclined_sweep_file(str(tmp_path), 7)
    text = open(path).read()
    assert "values = [1, 2, 3, 4, 5, 6, 7]" in text
    assert os.path.isabs(text.split('scene = "')[1].split('"')[0])


def test_inclined_sweep_file_refuses_a_changed_sweep(tmp_path, monkeypatch):
    root = tmp_path / "root"
    (root / "scenes" / "sweeps").mkdir(parents=True)
    (root / "scenes" / "sweeps" / "inclined.toml").write_text('scene = "../inclined-screen.toml"\n')  # no seed axis
    monkeypatch.setattr(msr, "ROOT", str(root))
    with pytest.raises(SystemExit) as e:
        msr.inclined_sweep_file(str(tmp_path), 7)
    assert e.value.code == 2
