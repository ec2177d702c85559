"""Campaign files: loading into Scenarios, grids, seeded draws, refusals naming file, line and key.

No flights here (fast); the runs are in tests/test_campaign_run.py.
"""

import math
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from landing.campaign import TURBULENCE_LEVELS, load_campaign, parse_campaign
from landing.cli import main
from core.errors import InputError
from landing.laws import LAWS
from landing.scenario import Scenario
from landing.store import scenario_key

ROOT = Path(__file__).resolve().parents[1]
CAMPAIGNS = ROOT / "campaigns"


def _write(tmp_path, text, name="c.toml"):
    p = tmp_path / name
    p.write_text(text)
    return p


def test_tiny_campaign_loads_into_the_cli_scenarios():
    c = load_campaign(CAMPAIGNS / "tiny.toml")
    assert c.name == "tiny"
    got = sorted((s.altitude_ft, s.downrange_ft) for s in c.scenarios)
    # the file says altitudes [1200, 1500] x downrange 12000..15000 step 3000 (stop included)
    assert got == [(1200.0, 12000.0), (1200.0, 15000.0), (1500.0, 12000.0), (1500.0, 15000.0)]
    # the same frozen dataclass `landing fly` builds, with the CLI's defaults for everything unset
    assert c.scenarios[0] == Scenario(aircraft="c182", impairments=("engine-out",), altitude_ft=1200.0,
                                      downrange_ft=12000.0, controller="baseline")


def test_grid_start_stop_step_includes_stop_and_products_every_axis(tmp_path):
    p = _write(tmp_path, """
aircraft = ["c182", "c172p"]
impairments = ["engine-out", ["engine-out", "elevator-stuck:+2@30"]]
laws = ["baseline"]
altitude_ft = {start = 2000, stop = 8000, step = 1000}
downrange_ft = {start = 10000, stop = 80000, step = 10000}
airspeed_fps = [200, 220.1]
""")
    c = load_campaign(p)
    # 2 aircraft x 2 impairment sets x 1 law x 7 altitudes x 8 downranges x 2 airspeeds
    assert len(c) == 2 * 2 * 7 * 8 * 2
    assert {s.altitude_ft for s in c.scenarios} == {2000.0 + 1000 * i for i in range(7)}
    assert max(s.downrange_ft for s in c.scenarios) == 80000.0
    combined = [s for s in c.scenarios if len(s.impairments) == 2][0]
    assert combined.holds("throttle") and combined.impairments[1].angle_deg == 2.0 and combined.impairments[1].onset_s == 30.0
    assert len({scenario_key(s) for s in c.scenarios}) == len(c)


def test_dispersions_are_drawn_per_seed_and_shared_across_grid_points(tmp_path):
    p = _write(tmp_path, """
altitude_ft = [3000, 4000]
downrange_ft = [30000, 40000]
seeds = 5
[dispersion]
wind_speed_kt = {uniform = [0, 15]}
wind_from_deg = {uniform = [0, 360]}
turbulence = "light"
mass_delta_pct = {uniform = [-5, 5]}
aero_scale = {CLalpha = {normal = [1.0, 0.05]}, Cmq = 0.9}
""")
    c = load_campaign(p)
    assert len(c) == 2 * 2 * 5
    by_seed = {}
    for s in c.scenarios:
        d = (s.wind_speed_kt, s.wind_from_deg, s.mass_delta_pct, s.aero_scale)
        by_seed.setdefault(s.seed, set()).add(d)
        assert 0 <= s.wind_speed_kt <= 15 and 0 <= s.wind_from_deg < 360 and -5 <= s.mass_delta_pct <= 5
        assert s.turbulence == "milspec" and s.turbulence_severity == TURBULENCE_LEVELS["light"] == 3
        assert dict(s.aero_scale)["Cmq"] == 0.9
    assert sorted(by_seed) == [0, 1, 2, 3, 4]
    assert all(len(v) == 1 for v in by_seed.values())  # one draw per seed, every grid point the same
    assert len({next(iter(v)) for v in by_seed.values()}) == 5  # five seeds, five different draws
    again = load_campaign(p)
    assert again.scenarios == c.scenarios  # loading twice draws the same



def test_normal_dispersions_have_the_stated_mean_and_standard_deviation():
    """``{normal = [mean, sd]}``: the second number is the standard deviation. 4000 seeds (seeded: the same draws
    every run): the sample mean and sd within 5 standard errors (sd/√n = 0.032 kt and sd/√(2n) = 0.022 kt for the
    wind; a variance reading of sd 2 gives 1.41, a square 4), and the Kolmogorov–Smirnov test against N(mean, sd)
    does not reject (p = 0.88 and 0.24 for these seeds; a scale off by √2 gives p < 1e-20)."""
    from scipy import stats

    c = parse_campaign("""name = "normal"
altitude_ft = 5000
downrange_ft = 45000
seeds = 4000
[dispersion]
wind_speed_kt = {normal = [20, 2]}
aero_scale = {CLalpha = {normal = [1.0, 0.05]}}
""")
    n = len(c)
    assert n == 4000
    for values, mean, sd in (([s.wind_speed_kt for s in c.scenarios], 20.0, 2.0),
                             ([dict(s.aero_scale)["CLalpha"] for s in c.scenarios], 1.0, 0.05)):
        x = np.asarray(values)
        assert abs(x.mean() - mean) < 5 * sd / np.sqrt(n), (x.mean(), mean)
        assert abs(x.std(ddof=1) - sd) < 5 * sd / np.sqrt(2 * n), f"sample sd {x.std(ddof=1):.4g}, stated sd {sd:g}"
        assert stats.kstest(x, "norm", args=(mean, sd)).pvalue > 1e-3

def test_cases_override_the_top_level_and_merge_dispersions(tmp_path):
    p = _write(tmp_path, """
aircraft = "c182"
altitude_ft = [4000, 4500, 5000]
[dispersion]
wind_speed_kt = 5
[[case]]
name = "one"
impairments = ["elevator-stuck:+2"]
downrange_ft = 50000
[[case]]
name = "two"
impairments = ["elevator-stuck:-2"]
downrange_ft = 100000
[case.dispersion]
wind_from_deg = 90
""")
    c = load_campaign(p)
    assert c.cases == ("one",) * 3 + ("two",) * 3
    one, two = c.scenarios[0], c.scenarios[3]
    assert (one.impairments[0].angle_deg, one.downrange_ft, one.wind_speed_kt, one.wind_from_deg) == (2.0, 50000.0, 5.0, 0.0)
    assert (two.impairments[0].angle_deg, two.downrange_ft, two.wind_speed_kt, two.wind_from_deg) == (-2.0, 100000.0, 5.0, 90.0)


@pytest.mark.parametrize("text, line, key, words", [
    ("altitude_ft = 5000\ndownrange_ft = 4e4\nwind = 3\n", 3, "wind", "one of the keys"),
    ("altitude_ft = [1000, 50000]\ndownrange_ft = 4e4\n", 1, "altitude_ft", "<= 20000"),
    ("altitude_ft = 5000\n\ndownrange_ft = {start = 10, stop = 5, step = 1}\n", 3, "downrange_ft", "stop >= start"),
    ("altitude_ft = 5000\ndownrange_ft = 4e4\nlaws = [\"baseline\", \"nope\"]\n", 3, "laws", "one of baseline"),
    ("altitude_ft = 5000\ndownrange_ft = 4e4\nimpairments = [\"engine-gone\"]\n", 3, "impairments", "engine-out; elevator-stuck:DEG"),
    ("altitude_ft = 5000\ndownrange_ft = 4e4\n[dispersion]\nturbulence = \"wild\"\n", 4, "dispersion.turbulence",
     "light"),
    ("altitude_ft = 5000\ndownrange_ft = 4e4\n[dispersion]\nwind_speed_kt = {gauss = [0, 1]}\n", 4,
     "dispersion.wind_speed_kt", "uniform"),
    ("altitude_ft = 5000\ndownrange_ft = 4e4\n[dispersion]\naero_scale = {CLbogus = 1.1}\n", 4,
     "dispersion.aero_scale", "CLalpha"),
    ("altitude_ft = 5000\ndownrange_ft = 4e4\n[dispersion]\nmass_delta_pct = 30\n", 4, "dispersion.mass_delta_pct",
     "<= 15"),
    ("altitude_ft = 5000\ndownrange_ft = 4e4\n[[case]]\nname = \"a\"\n[[case]]\nname = \"b\"\nseeds = 0\n", 7,
     "case[1].seeds", "count"),
    ("aircraft = \"design\"\naltitude_ft = 5000\ndownrange_ft = 4e4\n[dispersion]\nturbulence = \"light\"\n", 5,
     "dispersion.turbulence", "JSBSim aircraft"),
])
def test_a_malformed_campaign_is_refused_naming_file_line_key_and_value(tmp_path, text, line, key, words):
    p = _write(tmp_path, text)
    with pytest.raises(InputError) as err:
        load_campaign(p)
    msg = str(err.value)
    assert msg.startswith(f"{p}:{line}: {key}"), msg
    assert words in msg, msg
    assert "\n" not in msg


def test_unknown_law_lists_every_registered_law(tmp_path):
    p = _write(tmp_path, 'altitude_ft = 5000\ndownrange_ft = 4e4\nlaws = "lqr"\n')
    with pytest.raises(InputError) as err:
        load_campaign(p)
    assert all(name in str(err.value) for name in LAWS)


def test_toml_syntax_error_and_missing_grid_are_refused(tmp_path):
    with pytest.raises(InputError, match="line 2"):
        parse_campaign("altitude_ft = 5000\ndownrange_ft = = 3\n")
    with pytest.raises(InputError, match="downrange_ft"):
        parse_campaign("altitude_ft = 5000\n")


def test_cli_refuses_a_malformed_campaign_with_one_line_and_code_2(tmp_path, capsys):
    p = _write(tmp_path, "altitude_ft = 5000\ndownrange_ft = 4e4\nlaw = 'baseline'\n")
    assert main(["campaign", str(p), "--out", str(tmp_path / "o")]) == 2
    err = capsys.readouterr().err.strip()
    assert err.count("\n") == 0 and f"{p}:3: law" in err
    assert not (tmp_path / "o").exists()  # refused before anything was written
    assert main(["campaign", str(p), "--workers", "0"]) == 2
    assert main(["report", str(tmp_path / "nothing")]) == 2


def test_scenario_key_is_stable_across_processes_and_sensitive_to_every_field():
    s = Scenario(altitude_ft=3000.0, downrange_ft=30000.0, wind_speed_kt=7.25, seed=3)
    code = ("from landing.scenario import Scenario; from landing.store import scenario_key; "
            "print(scenario_key(Scenario(altitude_ft=3000.0, downrange_ft=30000.0, wind_speed_kt=7.25, seed=3)))")
    other = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True,
                           env={"PYTHONHASHSEED": "123", "PATH": "/usr/bin"}, cwd=ROOT).stdout.strip()
    assert other == scenario_key(s)
    variants = [Scenario(altitude_ft=3000.0, downrange_ft=30000.0, wind_speed_kt=7.25, seed=4),
                Scenario(altitude_ft=3000.0, downrange_ft=30000.0, wind_speed_kt=7.250000000001, seed=3),
                Scenario(altitude_ft=3000.0, downrange_ft=30000.0, wind_speed_kt=7.25, seed=3, controller="baseline",
                         impairments=("engine-out@1",))]
    assert len({scenario_key(v) for v in variants} | {scenario_key(s)}) == 4


def test_every_shipped_campaign_loads():
    sizes = {p.stem: len(load_campaign(p)) for p in sorted(CAMPAIGNS.glob("*.toml"))}
    assert {"tiny", "paper1_engine_out", "paper2_cases", "envelope", "dispersion"} <= set(sizes)
    assert sizes["tiny"] == 4
    env = load_campaign(CAMPAIGNS / "envelope.toml")
    assert min(s.altitude_ft for s in env.scenarios) == 2000 and max(s.altitude_ft for s in env.scenarios) == 8000
    assert min(s.downrange_ft for s in env.scenarios) == 10000 and max(s.downrange_ft for s in env.scenarios) == 80000
    assert {s.controller for s in env.scenarios} == set(LAWS)  # "all": every law that has landed
    disp = load_campaign(CAMPAIGNS / "dispersion.toml")
    assert {s.seed for s in disp.scenarios} == set(range(5))
    assert max(s.wind_speed_kt for s in disp.scenarios) <= 15 and max(abs(s.mass_delta_pct) for s in disp.scenarios) <= 5


def test_cli_refuses_a_scheduler_address_that_is_not_one(tmp_path, capsys):
    assert main(["campaign", str(CAMPAIGNS / "tiny.toml"), "--scheduler", "localhost:8786",
                 "--out", str(tmp_path / "o")]) == 2
    assert "--scheduler" in capsys.readouterr().err
    assert main(["campaign", str(CAMPAIGNS / "tiny.toml"), "--scheduler", "tcp://127.0.0.1:8786", "--workers", "2",
                 "--out", str(tmp_path / "o")]) == 2


def test_target_category_splits_landings_by_the_tolerance():
    from landing.report import target_category

    def row(outcome, err):
        return {"outcome": outcome, "td_downrange_error_ft": err}

    assert target_category(row("landed", 999.0), 1000.0) == "on target"
    assert target_category(row("landed", -1000.0), 1000.0) == "on target"  # the tolerance is inclusive
    assert target_category(row("landed", -1000.5), 1000.0) == "short"
    assert target_category(row("landed", 1200.0), 1000.0) == "long"
    assert target_category(row("hard", 0.0), 1000.0) == "not landed"  # a hard landing on the spot is not a landing


def test_headline_takes_worst_values_over_touchdowns_only():
    from landing.report import headline

    rows = [
        {"outcome": "landed", "td_first_contact": "main", "td_sink_rate_fps": 2.5, "td_downrange_error_ft": -300.0},
        {"outcome": "hard", "td_first_contact": "main", "td_sink_rate_fps": 12.0, "td_downrange_error_ft": 2500.0},
        # a crash in the air (pitch exceedance) carries the state at failure, not a touchdown
        {"outcome": "crash", "td_first_contact": "none", "td_sink_rate_fps": -85.0, "td_downrange_error_ft": -9e4},
        {"outcome": "unreachable", "td_first_contact": "none", "td_sink_rate_fps": float("nan"),
         "td_downrange_error_ft": float("nan")},
    ]
    h = headline(rows, tolerance_ft=1000.0)
    assert (h["runs"], h["landed"], h["on_target"]) == (4, 1, 1)
    assert h["soft_on_target"] == 1  # the landing: 2.5 ft/s (<= 3), 300 ft short (<= 300)
    rows[0]["td_downrange_error_ft"] = -300.5
    assert headline(rows)["soft_on_target"] == 0
    rows[0]["td_downrange_error_ft"], rows[0]["td_sink_rate_fps"] = -300.0, 3.01
    assert headline(rows)["soft_on_target"] == 0
    assert h["worst_sink_fps"] == 12.0 and h["worst_downrange_error_ft"] == 2500.0


def test_the_store_gives_back_what_was_committed(tmp_path):
    """A run committed with its history: the row, the wall time, the count and the history's columns (bit for bit,
    as floats) read back; a second commit of the same key changes nothing."""
    import numpy as np

    from landing.store import Store, history_to_npz_bytes

    hist = {"time_s": np.array([0.0, 0.1, 0.2]), "main_contact": np.array([False, False, True]),
            "downrange_ft": np.array([0.0, 22.0, 44.125])}
    with Store(tmp_path / "s") as st:
        assert st.count() == 0 and st.wall_times() == {}
        assert st.commit("k1", 0, "A", {"outcome": "landed", "sink_rate_fps": 1.5}, 2.25, history_to_npz_bytes(hist))
        assert st.commit("k2", 1, "", {"outcome": "unreachable", "sink_rate_fps": float("nan")}, 0.5, None)
        assert not st.commit("k1", 0, "A", {"outcome": "crash"}, 9.0, history_to_npz_bytes(hist))
        assert st.count() == 2 and st.wall_times() == {"k1": 2.25, "k2": 0.5}
        back = st.load_history("k1")
        assert sorted(back) == sorted(hist)
        for k, v in hist.items():
            assert back[k].dtype == np.float64 and np.array_equal(back[k], v.astype(float))
        rows = st.rows()
        assert [(r["key"], r["case"], r["outcome"]) for r in rows] == [("k1", "A", "landed"), ("k2", "", "unreachable")]
        assert rows[0]["history_file"] == "histories/k1.npz" and rows[1]["history_file"] == ""
        assert math.isnan(rows[1]["sink_rate_fps"])
