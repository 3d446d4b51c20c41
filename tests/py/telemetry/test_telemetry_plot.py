"""tools/plot writes valid, non-trivial PNGs of Fig. 7, Fig. 8 and the free-motion comparison."""
import pathlib
import subprocess

import lcm
import numpy as np
import pytest
from cuffsafe import event_t
from PIL import Image

import telemetry_synth as synth

ROOT = pathlib.Path(__file__).resolve().parents[3]
PLOT = ROOT / "tools" / "plot"
TAB_BLUE, TAB_RED = (31, 119, 180), (214, 39, 40)  # matplotlib's C0 and C3


def run_plot(*args):
    return subprocess.run([str(PLOT), *map(str, args)], capture_output=True, text=True, timeout=180)


def pixels_near(img, rgb, tol=30):
    a = np.asarray(img.convert("RGB"), dtype=int)
    return int((np.abs(a - np.array(rgb)).max(axis=2) <= tol).sum())


@pytest.fixture(scope="module")
def logs(tmp_path_factory):
    d = tmp_path_factory.mktemp("plot")
    paths = {"var_off": d / "var_off.lcm", "var_on": d / "var_on.lcm", "var_mass": d / "var_mass.lcm",
             "high": d / "high.lcm", "low": d / "low.lcm", "ttc": d / "ttc.lcm"}
    synth.write_run(paths["var_off"], duration_s=1.0)
    synth.write_run(paths["var_on"], duration_s=1.0, safecfg_on=True)
    synth.write_run(paths["var_mass"], duration_s=1.0, safecfg_on=True, safecfg_objective="effective_mass")
    synth.write_run(paths["ttc"], duration_s=1.0, schedule="ttc")
    synth.write_run(paths["high"], duration_s=1.0, impedance_mode="constant_high", e_scale=0.9)
    synth.write_run(paths["low"], duration_s=1.0, impedance_mode="constant_low", e_scale=2.5)
    return paths


@pytest.fixture(scope="module")
def plotted(logs, tmp_path_factory):
    out = tmp_path_factory.mktemp("figs") / "sub" / "dir"  # created by the tool
    r = run_plot(*logs.values(), "--out", out, "--dpi", 80)
    assert r.returncode == 0, r.stderr
    return out, r.stdout.split()


def test_all_figures_written_and_listed(plotted):
    out, listed = plotted
    names = {"fig7_manipulability.png", "fig8_var_off.png", "fig8_var_on.png", "fig8_var_mass.png", "fig8_high.png",
             "fig8_low.png", "fig8_ttc.png", "free_motion_accuracy.png"}
    assert {pathlib.Path(p).name for p in listed} == names
    assert {p.name for p in out.iterdir()} == names


def test_figures_are_valid_nontrivial_pngs(plotted):
    out, _ = plotted
    for p in out.iterdir():
        assert p.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n", p
        with Image.open(p) as img:
            img.verify()
        with Image.open(p) as img:
            assert img.width >= 600 and img.height >= 300, p
            a = np.asarray(img.convert("L"), dtype=float)
            assert a.std() > 10, f"{p} is nearly uniform"
            assert (a < 128).mean() > 0.01, f"{p} has almost no ink"


def test_fig7_draws_every_setting(plotted):
    out, _ = plotted
    with Image.open(out / "fig7_manipulability.png") as img:
        w = img.width
        # one column each, in both rows (m_c and m_u): off (four logs drawn over each other, the
        # last in C3), on raising m_c and on lowering m_u (one log each, in C0)
        for k, rgb in enumerate((TAB_RED, TAB_BLUE, TAB_BLUE)):
            for top in (True, False):
                box = (k * w // 3, 0 if top else img.height // 2, (k + 1) * w // 3,
                       img.height // 2 if top else img.height)
                assert pixels_near(img.crop(box), rgb) > 30, (k, top)  # an empty panel has 0


def test_fig8_draws_the_time_to_contact_with_that_schedule_only(plotted):
    out, _ = plotted
    with Image.open(out / "fig8_ttc.png") as img:
        assert pixels_near(img, (255, 0, 255)) > 100     # the dashed magenta line
    with Image.open(out / "fig8_var_off.png") as img:
        assert pixels_near(img, (255, 0, 255)) == 0


def test_accuracy_draws_every_mode(plotted):
    out, _ = plotted
    with Image.open(out / "free_motion_accuracy.png") as img:
        assert pixels_near(img, TAB_BLUE) > 200 and pixels_near(img, TAB_RED) > 200  # 1st and 4th log


def test_single_log_without_safe_configuration_still_plots(logs, tmp_path):
    r = run_plot(logs["var_off"], "--out", tmp_path, "--dpi", 60)
    assert r.returncode == 0, r.stderr
    assert sorted(p.name for p in tmp_path.iterdir()) == ["fig7_manipulability.png", "fig8_var_off.png",
                                                           "free_motion_accuracy.png"]


def test_log_without_plottable_data_is_an_error(tmp_path):
    p = tmp_path / "events.lcm"
    log = lcm.EventLog(str(p), "w")
    ev = event_t()
    ev.utime, ev.kind, ev.node, ev.detect_latency_ms, ev.detail = 1, "run_start", 0, -1.0, ""
    log.write_event(1, "CUFF_EVENT", ev.encode())
    log.close()
    r = run_plot(p, "--out", tmp_path / "o")
    assert r.returncode == 1 and "no figure" in r.stderr and str(p) in r.stderr


def test_truncated_log_is_an_error_naming_file_and_offset(logs, tmp_path):
    bad = tmp_path / "cut.lcm"
    bad.write_bytes(logs["high"].read_bytes()[:-7])
    r = run_plot(logs["var_off"], bad, "--out", tmp_path / "o")
    assert r.returncode == 1 and str(bad) in r.stderr and "byte offset" in r.stderr
    assert not (tmp_path / "o").exists()


def test_bad_command_lines(logs, tmp_path):
    r = run_plot(logs["var_off"])
    assert r.returncode == 2 and "--out" in r.stderr
    r = run_plot(logs["var_off"], "--out", tmp_path, "--dpi", "5")
    assert r.returncode == 2 and "--dpi" in r.stderr
