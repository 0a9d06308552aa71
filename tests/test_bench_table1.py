"""`bench table1` end to end at a small size, the shared output, and the bench CLI."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from workbench.bench.common import BenchmarkOutput, markdown_table, summarise
from workbench.bench.table1 import Table1Config, claims, run_table1

ROW_FIELDS = {
    "env",
    "planner",
    "mode",
    "runs",
    "success_rate",
    "cost_mean",
    "smoothed_cost_mean",
    "cost_median",
    "time_mean_s",
    "time_median_s",
    "samples_mean",
    "nodes_mean",
}


@pytest.fixture(scope="module")
def table1(tmp_path_factory):
    out = tmp_path_factory.mktemp("t1")
    cfg = Table1Config(runs=2, out=out, budget_samples=150, show_progress=False)
    return out, run_table1(cfg)


def test_writes_every_output(table1):
    out, _ = table1
    for name in (
        "results.json",
        "results.csv",
        "results.md",
        "cost.png",
        "time.png",
        "samples.png",
        "tree-table1-2d.png",
        "tree-table1-3d.png",
    ):
        assert (out / name).stat().st_size > 0, name


def test_results_json_has_the_spec_fields(table1):
    out, _ = table1
    doc = json.loads((out / "results.json").read_text())
    assert {"benchmark", "machine", "versions", "commit", "params", "rows"} <= set(doc)
    assert doc["benchmark"] == "table1" and doc["machine"]["cores"] >= 1
    assert len(doc["rows"]) == 2 * 9
    for row in doc["rows"]:
        assert ROW_FIELDS <= set(row)
    modes = {(r["planner"], r["mode"]) for r in doc["rows"]}
    assert ("rrt-star-connect", "budget") in modes and ("irrt", None) in modes


def test_irrt_cost_is_its_smoothed_cost(table1):
    _, result = table1
    for r in result["rows"]:
        if r["planner"] == "irrt":
            assert r["cost_mean"] == r["smoothed_cost_mean"]
        else:
            assert r["cost_mean"] == r["raw_cost_mean"]


def test_budget_rows_spend_the_budget(table1):
    _, result = table1
    for r in result["rows"]:
        if r["mode"] == "budget":
            assert r["samples_mean"] == 150


def test_claims_are_ratios_of_the_rows(table1):
    _, result = table1
    rows = result["rows"]
    by = {(r["env"], r["planner"], r["mode"]): r for r in rows}
    c = next(
        c
        for c in claims(rows)
        if c["claim"].startswith("samples") and c["mode"] == "budget" and c["env"] == "table1-2d"
    )
    expected = by[("table1-2d", "irrt", None)]["samples_mean"] / 150
    assert c["measured"] == pytest.approx(expected)
    assert "## The paper's claims, measured" in (table1[0] / "results.md").read_text()


def test_summarise_hand_computed():
    s = summarise([1.0, 2.0, 3.0, 4.0, float("nan"), None])
    assert (s["n"], s["mean"], s["median"]) == (4, 2.5, 2.5)
    assert s["p10"] == pytest.approx(1.3) and s["p90"] == pytest.approx(3.7)
    assert summarise([])["mean"] is None


def test_markdown_table_formats_nulls():
    md = markdown_table([{"a": 1.234, "b": None}], [("a", "A", "{:.1f}"), ("b", "B", "{}")])
    assert md.splitlines() == ["| A | B |", "|---|---|", "| 1.2 | - |"]


def test_benchmark_output_is_reusable(tmp_path):
    out = BenchmarkOutput("planning", tmp_path, {"runs": 1})
    paths = out.write(
        [{"planner": "irrt", "x": np.float64(1.5)}],
        plots={"p": lambda fig: fig.add_subplot().plot([0, 1])},
    )
    doc = json.loads(paths["json"].read_text())
    assert doc["rows"] == [{"planner": "irrt", "x": 1.5}] and Path(paths["p"]).exists()


def test_cli_missing_benchmark_module_exits_2(capsys):
    from workbench.cli import bench_cmd

    class Args:
        benchmark = "no-such-bench"
        runs = None

    assert bench_cmd.run(Args()) == 2
    assert "not available" in capsys.readouterr().err


def test_cli_table1_rejects_a_missing_env(tmp_path, capsys):
    from workbench.cli import main

    code = main(
        [
            "bench",
            "table1",
            "--env",
            str(tmp_path / "nope.json"),
            "--runs",
            "1",
            "--out",
            str(tmp_path),
        ]
    )
    assert code == 2 and "no such file" in capsys.readouterr().err
