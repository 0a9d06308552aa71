"""Parameter files (a sweep's best-params.json): `workbench plan --params FILE` and the page's
"Load parameters" take them, typed and validated as `--param` is."""

import json
import socket
from pathlib import Path

import pytest
import viser

from workbench.cli import main
from workbench.params_file import params_from_json

POINTS_2D = str(Path(__file__).resolve().parents[1] / "scenes" / "points" / "table1-2d.json")


def test_values_become_the_strings_a_param_would_give():
    text = '{"gamma": 0.6, "max_iterations": 3000, "bspline": false, "orientation": "paper"}'
    assert params_from_json(text) == {
        "gamma": "0.6",
        "max_iterations": "3000",
        "bspline": "false",
        "orientation": "paper",
    }


@pytest.mark.parametrize(
    "text, named",
    [("[1, 2]", "JSON object"), ("{nope", "not JSON"), ('{"gamma": [1]}', "gamma")],
)
def test_a_bad_file_is_refused_naming_the_problem(text, named):
    with pytest.raises(ValueError, match=named):
        params_from_json(text, "best.json")


def _result(tmp_path, *argv):
    out = tmp_path / "result.json"
    assert main(["plan", POINTS_2D, "--json", str(out), *argv]) == 0
    return json.loads(out.read_text())


def test_plan_with_a_params_file_equals_plan_with_the_same_params(tmp_path):
    best = tmp_path / "best-params.json"
    best.write_text(json.dumps({"gamma": 0.7, "p_goal": 0.8, "bspline": False}))
    from_file = _result(tmp_path, "--params", str(best))
    by_hand = _result(
        tmp_path, "--param", "gamma=0.7", "--param", "p_goal=0.8", "--param", "bspline=false"
    )
    assert from_file["params"]["gamma"] == 0.7 and from_file["params"]["p_goal"] == 0.8
    assert from_file["path"] == by_hand["path"]
    assert from_file["smoothed_path"] == by_hand["smoothed_path"]


def test_a_param_on_the_command_line_overrides_the_file(tmp_path):
    best = tmp_path / "best-params.json"
    best.write_text(json.dumps({"gamma": 0.7}))
    doc = _result(tmp_path, "--params", str(best), "--param", "gamma=0.3")
    assert doc["params"]["gamma"] == 0.3


@pytest.mark.parametrize(
    "content, named", [('{"gamma": 2.0}', "gamma"), ('{"bogus": 1}', "bogus"), ("[]", "object")]
)
def test_plan_with_a_bad_params_file_exits_2_naming_it(content, named, tmp_path, capsys):
    best = tmp_path / "best.json"
    best.write_text(content)
    assert main(["plan", POINTS_2D, "--params", str(best)]) == 2
    assert named in capsys.readouterr().err


def test_plan_with_a_missing_params_file_exits_2(tmp_path, capsys):
    assert main(["plan", POINTS_2D, "--params", str(tmp_path / "nope.json")]) == 2
    assert "--params" in capsys.readouterr().err


# -- the page's "Load parameters" ---------------------------------------------------------
@pytest.fixture(scope="module")
def controls():
    from workbench.server.controls import Controls

    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        port = s.getsockname()[1]
    server = viser.ViserServer(host="127.0.0.1", port=port, verbose=False)
    yield Controls(server.gui)
    server.stop()


def test_loading_parameters_sets_the_widgets_and_keeps_the_rest(controls):
    from workbench.server import params_upload

    doc = {"gamma": 0.35, "p_goal": 0.8, "max_iterations": 4000, "bspline": False}
    doc.update(endpoint_tries=2, orientation="paper")
    extras = params_upload.load(controls, "best-params.json", json.dumps(doc).encode())
    assert controls.sliders["gamma"].value == pytest.approx(0.35)
    assert controls.sliders["p_goal"].value == pytest.approx(0.8)
    assert controls.iterations.value == 4000
    assert controls.components["bspline"].value is False
    assert controls.endpoint_mode.value == "paper"
    assert extras == {"endpoint_tries": 2}
    controls.components["bspline"].value = True
    controls.endpoint_mode.value = "look-at"


@pytest.mark.parametrize(
    "doc, named",
    [
        ({"gamma": 0.35, "p_goal": 2.0}, "p_goal"),
        ({"gamma": 0.35, "bogus": 1}, "bogus"),
        ({"gamma": 0.35, "p_min": 0.6, "p_max": 0.5}, "p_m"),
    ],
)
def test_a_bad_parameter_file_changes_no_widget(controls, doc, named):
    from workbench.server import params_upload

    before = {k: s.value for k, s in controls.sliders.items()}
    with pytest.raises(ValueError, match=named):
        params_upload.load(controls, "bad.json", json.dumps(doc).encode())
    assert {k: s.value for k, s in controls.sliders.items()} == before
