"""Issue 21: campaign files and ``landing campaign`` options refused in one line naming file:line, key, value and what
is allowed, before any store is written; the shipped campaigns found by name, also outside the repository."""

import shutil
import socket
import subprocess
import sys
import time
from pathlib import Path

import pytest

import landing
from landing.campaign import MAX_RUNS, find_campaign, load_campaign, shipped_campaigns
from landing.cli import main
from core.errors import InputError

ROOT = Path(__file__).resolve().parents[1]
LANDING = str(Path(sys.executable).parent / "landing")
GRID = "altitude_ft = 1500\ndownrange_ft = 15000\n"


def refused(tmp_path, text, name="c.toml") -> str:
    p = tmp_path / name
    p.write_text(text)
    with pytest.raises(InputError) as err:
        load_campaign(p)
    msg = str(err.value)
    assert "\n" not in msg
    return msg.removeprefix(f"{p}")


def cli_refusal(capsys, argv) -> str:
    code = main(argv)
    out, err = capsys.readouterr()
    assert code == 2 and out == "", (out, err)
    lines = err.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("landing: error: "), err
    return lines[0]


# -- campaign files ----------------------------------------------------------------------------------------
def test_a_uniform_range_too_wide_for_floats_is_refused(tmp_path):
    msg = refused(tmp_path, GRID + "[dispersion]\nwind_speed_kt = {uniform = [-1.7e308, 1.7e308]}\n")  # OverflowError
    assert msg.startswith(":4: dispersion.wind_speed_kt.uniform: [-1.7e+308, 1.7e+308] is not allowed")
    assert "hi - lo a finite number" in msg


def test_a_grid_with_too_many_points_for_an_int_is_refused(tmp_path):
    msg = refused(tmp_path, "altitude_ft = 1500\ndownrange_ft = {start = 1, stop = 1e308, step = 1e-300}\n")
    assert msg.startswith(":2: downrange_ft: {'start': 1, 'stop': 1e+308, 'step': 1e-300} is not allowed")  # Overflow
    assert "at most 10000 grid points" in msg


def test_a_law_that_is_not_a_name_is_refused(tmp_path):
    msg = refused(tmp_path, GRID + 'laws = [["baseline"]]\n')  # was TypeError: unhashable type
    assert msg.startswith(":3: laws: ['baseline'] is not allowed; expected \"all\" or one of baseline")


def test_no_aircraft_is_refused(tmp_path):
    msg = refused(tmp_path, "aircraft = []\n" + GRID)  # was accepted: 0 runs, a store written
    assert msg.startswith(":1: aircraft: [] is not allowed") and "c182" in msg


def test_a_huge_grid_is_refused_before_any_scenario_is_built(tmp_path):
    text = "altitude_ft = {start = 10, stop = 10009, step = 1}\ndownrange_ft = {start = 1000, stop = 10999, step = 1}\n"
    t0 = time.perf_counter()
    msg = refused(tmp_path, text)
    took = time.perf_counter() - t0
    assert msg.startswith(": runs: 100000000 is not allowed") and f"at most {MAX_RUNS} runs" in msg
    assert "altitude_ft 10000 x downrange_ft 10000" in msg
    # it built 200,001 scenarios first (14-32 s); counting the axes takes ~0.1 s, and 5 s is far from both
    assert took < 5.0


def test_toml_syntax_errors_name_the_line(tmp_path):
    msg = refused(tmp_path, "altitude_ft = 1500\ndownrange_ft = = 3\n")
    assert msg.startswith(":2: TOML: 'downrange_ft = = 3' is not allowed; expected valid TOML")
    msg = refused(tmp_path, "altitude_ft = 1500\ndownrange_ft = [1,\n")
    assert msg.startswith(":2: TOML: ")  # "at end of document": the last line


def test_a_seed_beyond_jsbsims_range_names_the_seeds_line(tmp_path):
    msg = refused(tmp_path, GRID + "seeds = [4294967296]\n")
    assert msg.startswith(":3: seeds: 4294967296 is not allowed; expected an integer 0 .. 2147483645")


@pytest.mark.parametrize("text, line, key", [
    (GRID + "dispersion.wind_speed_kt = {gauss = [0, 1]}\n", 3, "dispersion.wind_speed_kt"),
    ("altitude_ft.start = 1500\n" + "downrange_ft = 15000\n", 1, "altitude_ft"),
    (GRID + '[dispersion]\n"aero_scale" . CLalpha = 9\n', 4, "dispersion.aero_scale.CLalpha"),
])
def test_dotted_keys_name_their_line(tmp_path, text, line, key):
    assert refused(tmp_path, text).startswith(f":{line}: {key}:")


@pytest.mark.parametrize("name", ["/abs/path", "../up", "a/b", "..", "", "tab\there"])
def test_a_name_that_is_not_one_directory_name_is_refused(tmp_path, name):
    msg = refused(tmp_path, f'name = "{name}"\n'.replace("\t", "\\t") + GRID)
    assert msg.startswith(f":1: name: {name!r} is not allowed") and "campaign_out/NAME" in msg


def test_an_absolute_name_cannot_put_the_store_outside_campaign_out(tmp_path, monkeypatch, capsys):
    target = tmp_path / "elsewhere"
    (tmp_path / "c.toml").write_text(f'name = "{target}"\n' + GRID)
    monkeypatch.chdir(tmp_path)
    cli_refusal(capsys, ["campaign", "c.toml", "--no-progress"])
    assert sorted(p.name for p in tmp_path.iterdir()) == ["c.toml"]


# -- landing campaign options ------------------------------------------------------------------------------
def test_an_out_that_cannot_be_created_is_refused(capsys):
    line = cli_refusal(capsys, ["campaign", "tiny", "--out", "/proc/nope/x"])  # was a traceback
    assert line.startswith("landing: error: --out: '/proc/nope/x' is not allowed") and "/proc/nope" in line


def test_an_unreachable_scheduler_is_refused_before_the_store_is_created(tmp_path, capsys):
    with socket.socket() as s:  # a port nobody listens on: bound, then released
        s.bind(("127.0.0.1", 0))
        port = s.getsockname()[1]
    out = tmp_path / "store"
    line = cli_refusal(capsys, ["campaign", "tiny", "--scheduler", f"tcp://127.0.0.1:{port}", "--out", str(out)])
    assert f"--scheduler: 'tcp://127.0.0.1:{port}' is not allowed; expected a reachable Dask scheduler" in line
    assert not out.exists()


@pytest.mark.parametrize("address", ["tcp://127.0.0.1", "tcp://:8786", "tcp://host:99999", "tcp://h:1/x", "h:1"])
def test_a_scheduler_that_is_not_an_address_is_refused(capsys, address):
    assert f"--scheduler: {address!r} is not allowed" in cli_refusal(capsys, ["campaign", "tiny",
                                                                               "--scheduler", address])


def test_check_loads_and_checks_without_writing(tmp_path, capsys):
    out = tmp_path / "new" / "store"
    assert main(["campaign", "tiny", "--check", "--out", str(out)]) == 0
    assert capsys.readouterr().out.strip() == f"checked (not run)  campaign tiny: 4 runs; store {out}"
    assert list(tmp_path.iterdir()) == []


# -- the shipped campaigns ---------------------------------------------------------------------------------
def test_shipped_campaigns_are_package_data_found_by_name():
    shipped = shipped_campaigns()
    assert {"tiny", "paper1_engine_out", "paper2_cases", "envelope", "dispersion", "aero_uncertainty"} <= set(shipped)
    # the installed package's own folder (site-packages on a plain install, the tree on an editable one)
    package = Path(landing.__file__).resolve().parent / "campaigns"
    assert all(p.resolve().parent == package for p in shipped.values())
    assert find_campaign("tiny") == find_campaign("tiny.toml") == shipped["tiny"]
    assert (ROOT / "campaigns" / "tiny.toml").read_text() == shipped["tiny"].read_text()  # the repository's link


def test_a_file_beats_a_shipped_name_and_a_missing_file_says_so(tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "tiny").write_text("name = 'mine'\n" + GRID)
    assert find_campaign("tiny") == Path("tiny")
    line = cli_refusal(capsys, ["campaign", "campaigns/tiny.toml"])  # was "... is not allowed" for a missing file
    assert "FILE: 'campaigns/tiny.toml' is not allowed" in line and "no such file: campaigns/tiny.toml" in line
    assert "shipped: " in line and "tiny" in line


def test_list_shows_every_shipped_campaign_with_its_runs(capsys):
    assert main(["campaign", "--list"]) == 0
    lines = capsys.readouterr().out.splitlines()
    for name, path in shipped_campaigns().items():
        row = next(ln for ln in lines if ln.split()[0] == name)
        assert f" {len(load_campaign(path))} runs " in row


def test_the_built_package_carries_the_campaigns_and_runs_them_from_anywhere(tmp_path):
    """What a non-editable install gets: setuptools' build of the package (pyproject's package list and data), used
    from a directory outside the checkout."""
    src = tmp_path / "src"
    src.mkdir()
    for name in ("pyproject.toml", "README.md"):
        shutil.copy(ROOT / name, src / name)
    for pkg in ("aircraft", "guidance", "hover", "multiagent", "landing", "telemetry"):
        shutil.copytree(ROOT / pkg, src / pkg, ignore=shutil.ignore_patterns("__pycache__"))
    lib = tmp_path / "lib"
    subprocess.run([sys.executable, "-c", "import setuptools; setuptools.setup()", "-q", "build_py", "--build-lib",
                    str(lib)], cwd=src, check=True, capture_output=True, timeout=120)
    assert sorted(p.name for p in (lib / "landing" / "campaigns").iterdir()) == sorted(
        p.name for p in (ROOT / "landing" / "campaigns").glob("*.toml"))
    away = tmp_path / "away"
    away.mkdir()
    env = {"PATH": "/usr/bin:/bin", "PYTHONPATH": str(lib), "OPENBLAS_NUM_THREADS": "1"}
    p = subprocess.run([sys.executable, "-m", "landing.cli", "campaign", "tiny", "--check", "--out", "X"], cwd=away,
                       env=env, capture_output=True, text=True, timeout=120)
    assert p.returncode == 0, p.stderr
    assert p.stdout.strip() == "checked (not run)  campaign tiny: 4 runs; store X"
    where = subprocess.run([sys.executable, "-c", "from landing.campaign import find_campaign; "
                            "print(find_campaign('tiny'))"], cwd=away, env=env, capture_output=True, text=True,
                           timeout=60).stdout.strip()
    assert where == str(lib / "landing" / "campaigns" / "tiny.toml")  # the built copy, not the checkout


#: every refusal of the loader, on a file named c.toml: the one line it prints (file:line: key: value, what is allowed)
REFUSALS = [
    ('aircraft = []\naltitude_ft = 5000\ndownrange_ft = 45000\n',
     'c.toml:1: aircraft: [] is not allowed; expected an aircraft or a non-empty list of: c182, c172p, pa28, design'),
    ('aircraft = ["c999"]\naltitude_ft = 5000\ndownrange_ft = 45000\n',
     "c.toml:1: aircraft: 'c999' is not allowed; expected one of c182, c172p, pa28, design"),
    ('aircraft = [3]\naltitude_ft = 5000\ndownrange_ft = 45000\n',
     'c.toml:1: aircraft: 3 is not allowed; expected one of c182, c172p, pa28, design'),
    ('aircraft = ["c182", "c182"]\naltitude_ft = 5000\ndownrange_ft = 45000\n',
     "c.toml:1: aircraft: ['c182', 'c182'] is not allowed; expected distinct aircraft"),
    ('altitude_ft = 5000\n',
     'c.toml: downrange_ft: None is not allowed; expected a grid for downrange_ft (number, list or {start, stop, step})'),
    ('downrange_ft = 45000\n',
     'c.toml: altitude_ft: None is not allowed; expected a grid for altitude_ft (number, list or {start, stop, step})'),
    ('altitude_ft = 5000\ndownrange_ft = 45000\nairspeed_fps = {start = 150, stop = 200}\n',
     "c.toml:3: airspeed_fps: {'start': 150, 'stop': 200} is not allowed; expected {start = , stop = , step = } (all three)"),
    ('altitude_ft = 5000\ndownrange_ft = 45000\nairspeed_fps = {start = 200, stop = 150, step = 10}\n',
     "c.toml:3: airspeed_fps: {'start': 200, 'stop': 150, 'step': 10} is not allowed; expected step > 0 and stop >= start"),
    ('altitude_ft = 5000\ndownrange_ft = 45000\nairspeed_fps = {start = 150, stop = 200, step = 0}\n',
     "c.toml:3: airspeed_fps: {'start': 150, 'stop': 200, 'step': 0} is not allowed; expected step > 0 and stop >= start"),
    ('altitude_ft = 5000\ndownrange_ft = 45000\nairspeed_fps = {start = 150, stop = 200, step = -5}\n',
     "c.toml:3: airspeed_fps: {'start': 150, 'stop': 200, 'step': -5} is not allowed; expected step > 0 and stop >= start"),
    ('altitude_ft = 5000\ndownrange_ft = 45000\nairspeed_fps = {start = 0, stop = 20000, step = 1}\n',
     "c.toml:3: airspeed_fps: {'start': 0, 'stop': 20000, 'step': 1} is not allowed; expected at most 10000 grid points"),
    ('altitude_ft = 5000\ndownrange_ft = 45000\nairspeed_fps = []\n',
     'c.toml:3: airspeed_fps: [] is not allowed; expected a non-empty list'),
    ('altitude_ft = 5000\ndownrange_ft = 45000\nairspeed_fps = [150, 150]\n',
     'c.toml:3: airspeed_fps: [150, 150] is not allowed; expected distinct values'),
    ('altitude_ft = 5000\ndownrange_ft = 45000\nairspeed_fps = ["fast"]\n',
     "c.toml:3: airspeed_fps: 'fast' is not allowed; expected a finite number"),
    ('altitude_ft = 5000\ndownrange_ft = 45000\nairspeed_fps = true\n',
     'c.toml:3: airspeed_fps: True is not allowed; expected a finite number'),
    ('altitude_ft = 5000\ndownrange_ft = 45000\nairspeed_fps = {start = "a", stop = 200, step = 10}\n',
     "c.toml:3: airspeed_fps.start: 'a' is not allowed; expected a finite number"),
    ('altitude_ft = 5000\ndownrange_ft = 45000\nseeds = true\n',
     'c.toml:3: seeds: True is not allowed; expected a count N (seeds 0..N-1) or a list of distinct integer seeds'),
    ('altitude_ft = 5000\ndownrange_ft = 45000\nseeds = 0\n',
     'c.toml:3: seeds: 0 is not allowed; expected a count 1 .. 10000'),
    ('altitude_ft = 5000\ndownrange_ft = 45000\nseeds = 10001\n',
     'c.toml:3: seeds: 10001 is not allowed; expected a count 1 .. 10000'),
    ('altitude_ft = 5000\ndownrange_ft = 45000\nseeds = [1, 1]\n',
     'c.toml:3: seeds: [1, 1] is not allowed; expected a count N (seeds 0..N-1) or a list of distinct integer seeds >= 0'),
    ('altitude_ft = 5000\ndownrange_ft = 45000\nseeds = [-1]\n',
     'c.toml:3: seeds: [-1] is not allowed; expected a count N (seeds 0..N-1) or a list of distinct integer seeds >= 0'),
    ('altitude_ft = 5000\ndownrange_ft = 45000\nseeds = []\n',
     'c.toml:3: seeds: [] is not allowed; expected a count N (seeds 0..N-1) or a list of distinct integer seeds >= 0'),
    ('altitude_ft = 5000\ndownrange_ft = 45000\nseeds = [true]\n',
     'c.toml:3: seeds: [True] is not allowed; expected a count N (seeds 0..N-1) or a list of distinct integer seeds >= 0'),
    ('altitude_ft = 5000\ndownrange_ft = 45000\nseeds = "3"\n',
     "c.toml:3: seeds: '3' is not allowed; expected a count N (seeds 0..N-1) or a list of distinct integer seeds >= 0"),
    ('altitude_ft = 5000\ndownrange_ft = 45000\nimpairments = []\n',
     'c.toml:3: impairments: [] is not allowed; expected a non-empty list of impairment sets'),
    ('altitude_ft = 5000\ndownrange_ft = 45000\nimpairments = ["engine-out", "bad-thing"]\n',
     "c.toml:3: impairments: 'bad-thing' is not allowed; expected engine-out; elevator-stuck:DEG (the surface angle, + trailing edge down) or elevator-stuck:hold (frozen where it is at the onset); aileron-stuck:DEG (the surface angle, + rolls right); flaps-stuck:DEG (the flap angle); each optionally @ONSET_S (seconds after the start)"),
    ('altitude_ft = 5000\ndownrange_ft = 45000\nimpairments = [["engine-out", 3]]\n',
     "c.toml:3: impairments: ['engine-out', 3] is not allowed; expected a spec string or a list of spec strings: engine-out; elevator-stuck:DEG (the surface angle, + trailing edge down) or elevator-stuck:hold (frozen where it is at the onset); aileron-stuck:DEG (the surface angle, + rolls right); flaps-stuck:DEG (the flap angle); each optionally @ONSET_S (seconds after the start)"),
    ('altitude_ft = 5000\ndownrange_ft = 45000\nimpairments = [[]]\n',
     'c.toml:3: impairments: [] is not allowed; expected a spec string or a list of spec strings: engine-out; elevator-stuck:DEG (the surface angle, + trailing edge down) or elevator-stuck:hold (frozen where it is at the onset); aileron-stuck:DEG (the surface angle, + rolls right); flaps-stuck:DEG (the flap angle); each optionally @ONSET_S (seconds after the start)'),
    ('altitude_ft = 5000\ndownrange_ft = 45000\nlaws = []\n',
     'c.toml:3: laws: [] is not allowed; expected "all" or a non-empty list of laws'),
    ('altitude_ft = 5000\ndownrange_ft = 45000\nlaws = ["baseline", "pid"]\n',
     'c.toml:3: laws: \'pid\' is not allowed; expected "all" or one of baseline, sosm, sdre'),
    ('altitude_ft = 5000\ndownrange_ft = 45000\nlaws = ["baseline", "baseline"]\n',
     "c.toml:3: laws: ['baseline', 'baseline'] is not allowed; expected distinct laws"),
    ('altitude_ft = 5000\ndownrange_ft = 45000\nlaws = [1]\n',
     'c.toml:3: laws: 1 is not allowed; expected "all" or one of baseline, sosm, sdre'),
    ('name = "a/b"\naltitude_ft = 5000\ndownrange_ft = 45000\n',
     "c.toml:1: name: 'a/b' is not allowed; expected one directory name of at most 100 printable characters (no / or \\, not . or ..): the store goes to campaign_out/NAME"),
    ('name = ""\naltitude_ft = 5000\ndownrange_ft = 45000\n',
     "c.toml:1: name: '' is not allowed; expected one directory name of at most 100 printable characters (no / or \\, not . or ..): the store goes to campaign_out/NAME"),
    ('name = ".."\naltitude_ft = 5000\ndownrange_ft = 45000\n',
     "c.toml:1: name: '..' is not allowed; expected one directory name of at most 100 printable characters (no / or \\, not . or ..): the store goes to campaign_out/NAME"),
    ('name = 3\naltitude_ft = 5000\ndownrange_ft = 45000\n',
     'c.toml:1: name: 3 is not allowed; expected one directory name of at most 100 printable characters (no / or \\, not . or ..): the store goes to campaign_out/NAME'),
    ('name = "xxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxx"\naltitude_ft = 5000\ndownrange_ft = 45000\n',
     "c.toml:1: name: 'xxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxx' is not allowed; expected one directory name of at most 100 printable characters (no / or \\, not . or ..): the store goes to campaign_out/NAME"),
    ('name = "a\\tb"\naltitude_ft = 5000\ndownrange_ft = 45000\n',
     "c.toml:1: name: 'a\\tb' is not allowed; expected one directory name of at most 100 printable characters (no / or \\, not . or ..): the store goes to campaign_out/NAME"),
    ('description = 3\naltitude_ft = 5000\ndownrange_ft = 45000\n',
     'c.toml:1: description: 3 is not allowed; expected a string'),
    ('altitude_ft = 5000\ndownrange_ft = 45000\ncase = 3\n',
     'c.toml:3: case: 3 is not allowed; expected an array of tables [[case]]'),
    ('altitude_ft = 5000\ndownrange_ft = 45000\ncase = []\n',
     'c.toml:3: case: [] is not allowed; expected an array of tables [[case]]'),
    ('altitude_ft = 5000\ndownrange_ft = 45000\ndispersion = 3\n',
     'c.toml:3: dispersion: 3 is not allowed; expected a table [dispersion]'),
    ('altitude_ft = 5000\ndownrange_ft = 45000\n[[case]]\nname = "A"\ndispersion = 3\n',
     'c.toml:5: case[0].dispersion: 3 is not allowed; expected a table [case.dispersion]'),
    ('altitude_ft = 5000\ndownrange_ft = 45000\n[[case]]\nname = "A"\nwind = 3\n',
     "c.toml:5: case[0].wind: 'wind' is not allowed; expected one of the keys name, aircraft, impairments, laws, altitude_ft, downrange_ft, airspeed_fps, site_bearing_deg, site_distance_ft, runway_heading_deg, runway_relative_deg, heading_deg, field_elevation_ft, law_rate_hz, dt_s, t_max_s, adaptation, guidance, runway_width_ft, seeds, dispersion"),
    ('altitude_ft = 5000\ndownrange_ft = 45000\n[[case]]\nname = "A"\n[[case]]\nname = "B"\n',
     "c.toml:1: altitude_ft: 'engine-out' is not allowed; expected each scenario once (case 'B' repeats one of case 'A': c182 baseline 5000 ft 45000 ft seed 0)"),
    ('altitude_ft = 5000\ndownrange_ft = 45000\n[dispersion]\nwind = 3\n',
     "c.toml:4: dispersion.wind: 'wind' is not allowed; expected one of the keys wind_speed_kt, wind_from_deg, wind_profile, turbulence, mass_delta_pct, cg_x_offset_in, aero_scale"),
    ('altitude_ft = 5000\ndownrange_ft = 45000\n[dispersion]\nwind_speed_kt = {uniform = [5, 1]}\n',
     'c.toml:4: dispersion.wind_speed_kt.uniform: [5, 1] is not allowed; expected lo <= hi, hi - lo a finite number'),
    ('altitude_ft = 5000\ndownrange_ft = 45000\n[dispersion]\nwind_speed_kt = {uniform = [1]}\n',
     'c.toml:4: dispersion.wind_speed_kt.uniform: [1] is not allowed; expected two numbers [lo, hi] / [mean, sd]'),
    ('altitude_ft = 5000\ndownrange_ft = 45000\n[dispersion]\nwind_speed_kt = {normal = [1, -1]}\n',
     'c.toml:4: dispersion.wind_speed_kt.normal: [1, -1] is not allowed; expected sd >= 0'),
    ('altitude_ft = 5000\ndownrange_ft = 45000\n[dispersion]\nwind_speed_kt = {choice = []}\n',
     'c.toml:4: dispersion.wind_speed_kt.choice: [] is not allowed; expected a non-empty list'),
    ('altitude_ft = 5000\ndownrange_ft = 45000\n[dispersion]\nwind_speed_kt = {uniform = [1, 2], normal = [1, 2]}\n',
     "c.toml:4: dispersion.wind_speed_kt: {'uniform': [1, 2], 'normal': [1, 2]} is not allowed; expected a number, {uniform = [lo, hi]}, {normal = [mean, sd]} or {choice = [v1, v2, ...]}"),
    ('altitude_ft = 5000\ndownrange_ft = 45000\n[dispersion]\nwind_speed_kt = {uniform = ["a", 2]}\n',
     "c.toml:4: dispersion.wind_speed_kt.uniform: 'a' is not allowed; expected a finite number"),
    ('altitude_ft = 5000\ndownrange_ft = 45000\n[dispersion]\nwind_speed_kt = 99\n',
     'c.toml:4: dispersion.wind_speed_kt: 99.0 is not allowed; expected a finite number >= 0 and <= 60 (scenario c182 baseline 5000 ft 45000 ft seed 0)'),
    ('altitude_ft = 5000\ndownrange_ft = 45000\n[dispersion]\nturbulence = "strong"\n',
     "c.toml:4: dispersion.turbulence: 'strong' is not allowed; expected none, light, moderate, severe or {model = , severity = }"),
    ('altitude_ft = 5000\ndownrange_ft = 45000\n[dispersion]\nturbulence = 3\n',
     'c.toml:4: dispersion.turbulence: 3 is not allowed; expected none, light, moderate, severe or {model = "milspec", severity = 1..7}'),
    ('altitude_ft = 5000\ndownrange_ft = 45000\n[dispersion]\nturbulence = {model = "milspec", severity = 9}\n',
     'c.toml:4: dispersion.turbulence: 9 is not allowed; expected an integer 1 .. 7 (3 light, 4 moderate, 6 severe) (scenario c182 baseline 5000 ft 45000 ft seed 0)'),
    ('altitude_ft = 5000\ndownrange_ft = 45000\n[dispersion]\naero_scale = {}\n',
     'c.toml:4: dispersion.aero_scale: {} is not allowed; expected a table {COEFFICIENT = factor or distribution, ...}'),
    ('altitude_ft = 5000\ndownrange_ft = 45000\n[dispersion]\naero_scale = 3\n',
     'c.toml:4: dispersion.aero_scale: 3 is not allowed; expected a table {COEFFICIENT = factor or distribution, ...}'),
    ('altitude_ft = 5000\ndownrange_ft = 45000\n[dispersion]\naero_scale = {CLalpha = -1}\n',
     'c.toml:4: dispersion.aero_scale.CLalpha: -1.0 is not allowed; expected a finite number > 0 and <= 3 (scenario c182 baseline 5000 ft 45000 ft seed 0)'),
    ('altitude_ft = 5000\ndownrange_ft = 45000\n[dispersion]\naero_scale = {CLalpha = {uniform = [0.5, 9]}}\n',
     'c.toml:4: dispersion.aero_scale.CLalpha: 5.914174342232362 is not allowed; expected a finite number > 0 and <= 3 (scenario c182 baseline 5000 ft 45000 ft seed 0)'),
    ('altitude_ft = 5000\ndownrange_ft = 45000\n[dispersion]\nmass_delta_pct = {choice = [0, 40]}\n',
     'c.toml:4: dispersion.mass_delta_pct: 40.0 is not allowed; expected a finite number >= -7.5 and <= 15 (scenario c182 baseline 5000 ft 45000 ft seed 0)'),
    ('altitude_ft = 5000\ndownrange_ft = 45000\nheading_deg = "north"\n',
     "c.toml:3: heading_deg: 'north' is not allowed; expected a finite number"),
    ('altitude_ft = 5000\ndownrange_ft = 45000\nadaptation = 1\n',
     'c.toml:3: adaptation: 1 is not allowed; expected true or false'),
    ('altitude_ft = 5000\ndownrange_ft = 45000\nlaw_rate_hz = 0\n',
     'c.toml:3: law_rate_hz: 0.0 is not allowed; expected a finite number >= 0.5 and <= 1000 (scenario c182 baseline 5000 ft 45000 ft seed 0)'),
    ('altitude_ft = [5000, 6000]\ndownrange_ft = 45000\n[[case]]\nname = "A"\n[[case]]\nname = "B"\naltitude_ft = 5000\n',
     "c.toml:7: case[1].altitude_ft: 'engine-out' is not allowed; expected each scenario once (case 'B' repeats one of case 'A': c182 baseline 5000 ft 45000 ft seed 0)"),
    ('altitude_ft = {start = 1000, stop = 20000, step = 0.1}\ndownrange_ft = {start = 1000, stop = 200000, step = 100}\n',
     "c.toml:1: altitude_ft: {'start': 1000, 'stop': 20000, 'step': 0.1} is not allowed; expected at most 10000 grid points"),
    ('x = [\n',
     "c.toml:1: TOML: 'x = [' is not allowed; expected valid TOML (Invalid value (at end of document))"),
    ('altitude_ft = 5000\ndownrange_ft = 45000\nname = "a"\nname = "b"\n',
     'c.toml:4: TOML: \'name = "b"\' is not allowed; expected valid TOML (Cannot overwrite a value (at line 4, column 11))'),
    ('altitude_ft = 5000\ndownrange_ft = 45000\n[[case]]\nname = "A"\n[case.dispersion]\nwind_speed_kt = -5\n',
     'c.toml:6: case[0].dispersion.wind_speed_kt: -5.0 is not allowed; expected a finite number >= 0 and <= 60 (scenario c182 baseline 5000 ft 45000 ft seed 0)'),
    ('altitude_ft = 5000\ndownrange_ft = 45000\n"quoted key" = 1\n',
     "c.toml:3: quoted key: 'quoted key' is not allowed; expected one of the keys name, description, aircraft, impairments, laws, altitude_ft, downrange_ft, airspeed_fps, site_bearing_deg, site_distance_ft, runway_heading_deg, runway_relative_deg, heading_deg, field_elevation_ft, law_rate_hz, dt_s, t_max_s, adaptation, guidance, runway_width_ft, seeds, dispersion, case"),
    ('altitude_ft = 5000\ndownrange_ft = 45000\na.b = 1\n',
     "c.toml:3: a: 'a' is not allowed; expected one of the keys name, description, aircraft, impairments, laws, altitude_ft, downrange_ft, airspeed_fps, site_bearing_deg, site_distance_ft, runway_heading_deg, runway_relative_deg, heading_deg, field_elevation_ft, law_rate_hz, dt_s, t_max_s, adaptation, guidance, runway_width_ft, seeds, dispersion, case"),
]


@pytest.mark.parametrize("text, line", REFUSALS, ids=[f"refusal{i}" for i in range(len(REFUSALS))])
def test_every_refusal_names_the_file_line_key_value_and_what_is_allowed(text, line):
    """Each refusal of campaign.py, one case each: the exact line a user sees (issue 21, mutation testing)."""
    from pathlib import Path

    from landing.campaign import parse_campaign

    with pytest.raises(InputError) as err:
        parse_campaign(text, path=Path("c.toml"))
    assert str(err.value) == line


def test_the_loaders_defaults_and_accepted_forms():
    from landing.campaign import parse_campaign

    c = parse_campaign("altitude_ft = 5000\ndownrange_ft = {start = 40000, stop = 41000, step = 500}\n"
                       "seeds = [3, 7]\nlaws = \"all\"\nimpairments = [\"engine-out\", [\"engine-out\", \"flaps-stuck:10@5\"]]\n"
                       "description = \"d\"\n[[case]]\nname = \"A\"\n[[case]]\nheading_deg = 90\n")
    assert (c.name, c.description, c.path) == ("campaign", "d", None)
    s = c.scenarios
    assert {x.airspeed_fps for x in s} == {220.1}  # the default start speed (the papers')
    assert sorted({x.downrange_ft for x in s}) == [40_000.0, 40_500.0, 41_000.0]  # stop included
    assert sorted({x.seed for x in s}) == [3, 7] and {x.controller for x in s} == {"baseline", "sosm", "sdre"}
    assert {tuple(i.label for i in x.impairments) for x in s} == {("engine-out",), ("engine-out", "flaps-stuck:10")}
    assert set(c.cases) == {"A", "case1"} and len(c) == 2 * 3 * 2 * 3 * 2
    assert {x.heading_deg for x, case in zip(s, c.cases) if case == "case1"} == {90.0}
    one = parse_campaign("altitude_ft = 5000\ndownrange_ft = 45000\n", name="given")
    assert one.name == "given" and len(one) == 1 and one.cases == ("",) and one.scenarios[0].seed == 0
    assert one.scenarios[0].controller == "baseline" and one.scenarios[0].impairments[0].label == "engine-out"

def test_a_toml_error_shows_the_bad_line_cut_to_80_characters_and_the_file_or_campaign():
    from pathlib import Path

    from landing.campaign import parse_campaign

    long = 'name = "' + "a" * 100
    with pytest.raises(InputError) as err:
        parse_campaign("altitude_ft = 5000\n" + long + "\n", path=Path("c.toml"))
    e = err.value
    assert e.field == "c.toml:2: TOML" and e.value == long[:77] + "..." and len(e.value) == 80
    assert e.allowed.startswith("valid TOML (") and "at line 2" in e.allowed
    with pytest.raises(InputError) as err:
        parse_campaign("x = 1\ny = [\n")
    assert err.value.field == "campaign:2: TOML" and err.value.value == "y = ["
    exactly = "z = [" + "1," * 37 + "1"  # 80 characters: shown whole
    assert len(exactly) == 80
    with pytest.raises(InputError) as err:
        parse_campaign(exactly + "\n")
    assert err.value.value == exactly


def test_drawn_wind_directions_wrap_into_0_360_and_every_dispersion_key_is_drawn():
    from landing.campaign import parse_campaign

    c = parse_campaign("altitude_ft = 5000\ndownrange_ft = 45000\nseeds = 40\n[dispersion]\n"
                       "wind_speed_kt = 5\nwind_from_deg = {uniform = [350, 370]}\ncg_x_offset_in = {uniform = [-1, 1]}\n"
                       "mass_delta_pct = {choice = [-2, 2]}\n")
    w = [s.wind_from_deg for s in c.scenarios]
    assert all(0.0 <= x < 360.0 for x in w) and any(x < 10.0 for x in w) and any(x >= 350.0 for x in w)
    cg = [s.cg_x_offset_in for s in c.scenarios]
    assert all(-1.0 <= x <= 1.0 for x in cg) and len(set(cg)) == 40
    assert {s.mass_delta_pct for s in c.scenarios} == {-2.0, 2.0} and {s.wind_speed_kt for s in c.scenarios} == {5.0}
