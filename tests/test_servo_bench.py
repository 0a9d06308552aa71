"""`workbench bench servo` writes its rows and meets the paper case's requirements."""

from __future__ import annotations

import json

from workbench.cli import main


def test_bench_servo_rows(tmp_path):
    assert main(["bench", "servo", "--runs", "2", "--seed", "3", "--out", str(tmp_path)]) == 0
    doc = json.loads((tmp_path / "results.json").read_text())
    assert doc["benchmark"] == "servo"
    keys = {
        "case",
        "centred_time_s",
        "depth_time_s",
        "overshoot_m",
        "peak_speed_m_s",
        "final_error_px",
        "final_depth_error_m",
    }
    assert all(keys <= set(r) for r in doc["rows"])
    paper = next(r for r in doc["rows"] if r["case"] == "paper eq19")
    assert paper["centred_time_s"] < paper["depth_time_s"]
    assert paper["overshoot_m"] == 0.0 and paper["final_error_px"] < 1.0
    for name in ("pixel_trajectory", "camera_path", "errors", "velocities"):
        assert (tmp_path / f"{name}.png").exists()
