"""The shipped campaigns run end to end (slow: minutes each; run with -m slow).

The envelope sweep (105 runs per law) is not run here; see /work/notes/issue-5.md for its maps.
"""

from pathlib import Path

import pytest

from landing.campaign import load_campaign
from landing.report import write_report
from landing.runner import run_campaign
from landing.store import Store, scenario_key

CAMPAIGNS = Path(__file__).resolve().parents[1] / "campaigns"


@pytest.mark.slow
@pytest.mark.parametrize("name", ["paper1_engine_out", "paper2_cases", "dispersion", "aero_uncertainty", "wind",
                                  "dispersion_path", "frozen_elevator"])
def test_shipped_campaign_runs_completely_without_errors(name, tmp_path):
    camp = load_campaign(CAMPAIGNS / f"{name}.toml")
    stats = run_campaign(camp, tmp_path, workers=2, progress=False)
    assert stats.ran == len(camp)
    with Store(tmp_path) as st:
        rows = st.rows()
    assert {r["key"] for r in rows} == {scenario_key(s) for s in camp.scenarios}
    errors = [(r["key"], r["reason"]) for r in rows if r["outcome"] == "error"]
    assert errors == []  # an exception in our code is a bug, whatever the aircraft did
    report = write_report(tmp_path).read_text()
    assert all(f"| {law} |" in report for law in {s.controller for s in camp.scenarios})
