"""docs/tutorial.ipynb runs from top to bottom (issue 26, item 6), executed by nbclient in a scratch
folder as a reader would run it, and its cells leave what the text says they leave."""

from __future__ import annotations

import json
import os
from pathlib import Path

import nbclient
import nbformat
import pytest

from wisardq.sim.world import load_world

TUTORIAL = Path(__file__).resolve().parent.parent / "docs" / "tutorial.ipynb"


def _stream_text(nb: nbformat.NotebookNode) -> str:
    return "".join(o.get("text", "") for c in nb.cells if c.cell_type == "code" for o in c.get("outputs", [])
                   if o.get("output_type") == "stream" and o.get("name") == "stdout")  # fmt: skip


@pytest.mark.slow
def test_the_tutorial_runs_top_to_bottom_and_leaves_what_it_says(tmp_path, monkeypatch):
    monkeypatch.setenv("SDL_VIDEODRIVER", "dummy")  # the view cell runs headless (--screenshot)
    nb = nbformat.read(TUTORIAL, as_version=4)
    assert all(not c.get("outputs") for c in nb.cells if c.cell_type == "code"), "commit the notebook without outputs"
    client = nbclient.NotebookClient(nb, timeout=900, kernel_name="python3",
                                     resources={"metadata": {"path": str(tmp_path)}})  # fmt: skip
    client.execute()  # a cell that raises fails the test (CellExecutionError)
    errors = [o for c in nb.cells if c.cell_type == "code" for o in c.get("outputs", []) if o.output_type == "error"]
    assert not errors
    runs = tmp_path / "tutorial-runs"
    for folder in ("first", "rooms", "my-bot", "ev3"):
        assert json.loads((runs / folder / "metrics.json").read_text())["cycles"] > 0, folder
    assert load_world(runs / "rooms-7.yaml").name == "gen-rooms-7"
    assert (runs / "view.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert {"knowledge.json", "wisardq_brick.py"} <= set(os.listdir(runs / "brick"))
    text = _stream_text(nb)
    assert "states invented by AutoWiSARD" in text and "autowisard+q  leader+sarsa" in text
    evaluated = [line for line in text.splitlines() if line.startswith(("rooms-7.yaml:", "rooms-8.yaml:"))]
    assert len(evaluated) == 2 and all("unseen readings" in line for line in evaluated)
    mine = json.loads((runs / "my-bot" / "metrics.json").read_text())
    assert mine["robot"] == "my-bot" and mine["states"] > 0 and "my-bot:" in text  # the robot file ran
    table = [line.split() for line in text.splitlines() if line.split()[:1] in (["11"], ["12"], ["13"])]
    assert len(table) == 3 and all(len(row) == 3 and row[1].isdigit() and row[2].isdigit() for row in table)
