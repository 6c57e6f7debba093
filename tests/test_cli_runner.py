"""The installed `hydraulic-servo` command, run from a temporary folder: the
notes it gives about what a run can and cannot show (a parameter the law
does not read, a run too short to judge settling), figures whose titles,
axes and footers follow the values that ran, and progress where it works."""

import pathlib

from test_cli_values import SHORT, hs, png_text

SHORT_P = SHORT.replace('controller = { law = "ISMC_realizable", switching = "sign", lambda = 90.0, '
                        'discretization = "implicit" }',
                        'controller = { law = "P", k0 = 0.5 }').replace('name = "short"', 'name = "short_p"')


def write(tmp_path, text=SHORT, name="short.toml") -> pathlib.Path:
    (tmp_path / name).write_text(text)
    return tmp_path


def run_file(cwd, name, *args):
    return hs(["run", "--file", name, "--jobs", "1", "--quiet", *args], cwd)


def notes(stderr: str) -> list[str]:
    return [ln for ln in stderr.splitlines() if ln.startswith("cosim: note:")]


# --- a parameter the law does not read ------------------------------------------

def test_a_parameter_the_law_does_not_read_is_one_note_and_the_run_goes_on(tmp_path):
    write(tmp_path)
    out = run_file(tmp_path, "short.toml", "--set", "controller.k0=50", "--out", "res")
    assert out.returncode == 0, out.stderr
    (line,) = notes(out.stderr)
    assert "--set controller.k0=50" in line and "short (law = ISMC_realizable)" in line, line
    assert "does not read k0" in line and "P, PI, PI_antiwindup" in line, line
    assert (tmp_path / "res" / "short+controller.k0=50.csv").is_file()
    summary = (tmp_path / "res" / "summary.md").read_text()
    assert f"Note: {line.removeprefix('cosim: note: ')}" in summary


def test_a_parameter_the_law_reads_gets_no_note(tmp_path):
    write(tmp_path, SHORT_P, "p.toml")
    out = run_file(tmp_path, "p.toml", "--set", "k0=0.7", "--set", "plant.kl=140000", "--out", "res")
    assert out.returncode == 0, out.stderr
    assert notes(out.stderr) == [], out.stderr


def test_a_parameter_of_another_switching_function_is_noted(tmp_path):
    """phi is read by the sliding-mode laws with switching = sat only; the
    note goes away when the same command also sets switching = sat."""
    write(tmp_path)
    out = run_file(tmp_path, "short.toml", "--set", "phi=3e5", "--out", "a")
    assert out.returncode == 0, out.stderr
    (line,) = notes(out.stderr)
    assert "switching = sign" in line and "with switching = sat" in line, line
    out = run_file(tmp_path, "short.toml", "--set", "phi=3e5", "--set", "switching=sat", "--out", "b")
    assert out.returncode == 0, out.stderr
    assert notes(out.stderr) == [], out.stderr


def test_the_note_counts_the_scenarios_of_another_law(tmp_path):
    """Two scenarios of the same file, one P and one sliding-mode: k0 is
    noted once, naming only the sliding-mode one."""
    write(tmp_path, SHORT + SHORT_P.split("[[scenario]]")[1].join(["[[scenario]]", ""]), "two.toml")
    out = hs(["run", "--file", "two.toml", "--jobs", "1", "--quiet", "--set", "controller.k0=0.7",
              "--out", "res"], tmp_path)
    assert out.returncode == 0, out.stderr
    (line,) = notes(out.stderr)
    assert "scenario short (" in line and "short_p" not in line, line


def test_sweep_notes_a_varied_parameter_the_law_does_not_read(tmp_path):
    write(tmp_path)
    out = hs(["sweep", "short", "--file", "short.toml", "--vary", "controller.k0=0.1:1", "--samples", "2",
              "--quiet", "--out", "sw"], tmp_path)
    assert out.returncode == 0, out.stderr
    (line,) = [ln for ln in out.stderr.splitlines() if ln.startswith("cosim sweep: note:")]
    assert "--vary controller.k0=0.1:1" in line and "does not read k0" in line, line


# --- settling judged only where the run is long enough ---------------------------

def verdicts(text: str) -> str:
    """The lines of the list of disagreements and unsettled runs."""
    return "\n".join(ln for ln in text.splitlines() if ln.startswith("- **"))


def summary_row(text: str, n: int = 1) -> str:
    return next(ln for ln in text.splitlines() if ln.startswith(f"| {n} |"))


def test_a_run_shorter_than_the_approach_is_too_short_to_judge(tmp_path):
    """Scenario 5 stopped at 0.5 s: y first reaches the band at about 0.35 s,
    so the last 0.5 s are the approach, not a steady state."""
    out = hs(["run", "--scenario", "realizable_sign", "--set", "stop_time=0.5", "--jobs", "1", "--quiet",
              "--out", "res"], tmp_path)
    assert out.returncode == 0, out.stderr
    text = (tmp_path / "res" / "summary.md").read_text()
    assert "(too short to judge)" in summary_row(text)
    assert "did not settle" not in verdicts(text) + verdicts(out.stdout)
    assert "too short to judge whether y settles: y first reaches the ±5 % band at 0.3" in out.stdout


def test_a_run_that_never_reaches_the_band_while_moving_is_too_short_to_judge(tmp_path):
    write(tmp_path)  # 50 ms, compared with the paper's Ts5% = 0.35 s as the file has it
    out = run_file(tmp_path, "short.toml", "--out", "res")
    assert out.returncode == 0, out.stderr
    text = (tmp_path / "res" / "summary.md").read_text()
    assert "(too short to judge)" in summary_row(text) and "did not settle" not in verdicts(text)
    assert "has not reached the ±5 % band of y_ref by the end of the run, 0.05 s, and is still moving" in text
    assert "it is not compared with the paper" in text and "settles later" not in text


def test_a_run_long_enough_is_still_judged(tmp_path):
    """The same scenario at 1 s: 0.35 s to the band, judged from 0.85 s on; it settles."""
    out = hs(["run", "--scenario", "realizable_sign", "--set", "stop_time=1", "--jobs", "1", "--quiet",
              "--out", "res"], tmp_path)
    assert out.returncode == 0, out.stderr
    text = (tmp_path / "res" / "summary.md").read_text()
    assert "too short to judge whether" not in text and "(too short" not in text
    assert "did not settle" not in verdicts(text) and "(did not settle)" not in text
    ts = summary_row(text).split("|")[7].strip()
    assert 0.3 < float(ts) < 0.4, ts


# --- titles from the values that ran --------------------------------------------

def test_titles_of_a_tuned_run_show_the_values_that_ran(tmp_path):
    """The file says "Scenario 7 at h = 1 ms" (lambda = 90); a run with
    lambda = 60 and h = 0.5 ms must not say so anywhere in its titles."""
    out = hs(["run", "--scenario", "observer_1ms_implicit", "--set", "controller.lambda=60",
              "--step", "5e-4", "--set", "stop_time=0.1", "--jobs", "1", "--quiet", "--out", "res"], tmp_path)
    assert out.returncode == 0, out.stderr
    pngs = sorted((tmp_path / "res").glob("observer_1ms_implicit+*.png"))
    assert len(pngs) == 4, pngs  # states, control, observer, observer_start
    for png in pngs:
        title = png_text(png)["Title"]
        assert "lambda = 60" in title and "h = 0.0005 s" in title, (png.name, title)
        assert "lambda = 90" not in title and "1 ms" not in title, (png.name, title)
    row = summary_row((tmp_path / "res" / "summary.md").read_text())
    assert "lambda = 60" in row and "lambda = 90" not in row and "1 ms" not in row


# --- the figure phase: progress, and long records drawn thinned --------------------

def test_the_figure_phase_reports_each_figure(tmp_path):
    write(tmp_path)
    out = hs(["run", "--file", "short.toml", "--jobs", "1", "--out", "res"], tmp_path)
    assert out.returncode == 0, out.stderr
    lines = out.stderr.splitlines()
    start = lines.index("[short] writing short.csv and the figures")
    wrote = [ln for ln in lines[start:] if ln.startswith("[short] wrote ")]
    assert [ln.split()[2] for ln in wrote] == ["short_states.png", "short_control.png"], lines
    assert any(ln.startswith("cosim: writing the figures across scenarios and res/summary.md")
               for ln in lines[start:]), lines


def test_thinning_keeps_every_spike_and_the_band_of_a_long_record():
    import numpy as np

    from cosim import plots

    t = np.arange(300_001) * 1e-5
    y = 0.2 * np.sin(40 * t) + 1e-3 * (-1.0) ** np.arange(t.size)  # chattering on a slow wave
    y[123_457] = 9.0  # one sample's spike
    y[200_000:200_010] = np.nan
    tt, yy = plots.thin(t, y)
    assert tt.size < 3 * plots.THIN + 2 < t.size
    assert np.all(np.diff(tt) > 0) and tt[0] == t[0] and tt[-1] == t[-1]
    assert np.nanmax(yy) == 9.0 and 123_457 * 1e-5 in tt
    assert np.nanmin(yy) == np.nanmin(y)
    assert np.isnan(yy).any()  # the gap stays a gap
    short_t, short_y = plots.thin(t[:1000], y[:1000])
    assert short_t.size == 1000  # a short record is drawn as it is


def test_figures_read_the_start_values_of_the_fmus_that_ran(tmp_path, monkeypatch):
    """The figures take Pr, Ps, phi, kl, b from the FMUs the run used (--dist),
    not from the repository's dist/: here the default FMUs do not exist."""
    import shutil

    from conftest import FMUS
    from cosim import plots, runner, scenarios

    fmus = {}
    for role, p in FMUS.items():
        fmus[role] = tmp_path / p.name
        shutil.copy(p, fmus[role])
    monkeypatch.setattr(runner, "FMUS", {r: tmp_path / "nowhere" / p.name for r, p in FMUS.items()})
    sc = scenarios.select(scenarios.load(), ["observer"])[0]
    import dataclasses

    sc = dataclasses.replace(sc, stop_time=0.01)
    run = runner.simulate(sc, fmus, progress=None)
    names = plots.plot_run(run, tmp_path)
    assert names == ["observer_states.png", "observer_control.png", "observer_observer.png",
                     "observer_observer_start.png"]


# --- figures: units, robust limits, the command line, sweep maps -------------------

def test_observer_figure_has_units_on_every_axis_and_a_spike_does_not_flatten_it(tmp_path):
    """Scenario 7: v_hat starts with a spike to about 9 m/s within the first
    few ms while v + d stays below 1.1 m/s; the velocity panel is limited to
    the bulk of the samples and says what it clipped."""
    out = hs(["run", "--scenario", "observer", "--jobs", "1", "--quiet", "--out", "res"], tmp_path)
    assert out.returncode == 0, out.stderr
    panels = png_text(tmp_path / "res" / "observer_observer.png")["Axes"].split(" | ")
    assert len(panels) == 3, panels
    for panel, unit in zip(panels, ("[m]", "[m/s]", "[N]")):
        label = next(p for p in panel.split("; ") if p.startswith("y: "))
        assert label.endswith(unit) and len(label) > len(f"y: {unit}"), panel
    assert "clipped" in panels[1] and "v̂ up to 9" in panels[1], panels[1]
    states = png_text(tmp_path / "res" / "observer_states.png")["Axes"]
    assert "y: velocity v [m/s]" in states


def test_robust_limits_clip_a_spike_and_leave_a_plain_signal_alone():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import numpy as np

    from cosim import plots

    t = np.linspace(0, 3, 30_001)
    v = 0.5 * np.exp(-t)
    spiky = v.copy()
    spiky[10:20] = 9.0
    fig, (a, b) = plt.subplots(2)
    a.plot(t, spiky)
    marks = plots.robust_ylim(a, t, {"v̂": spiky}, "m/s")
    assert marks == ["v̂ up to 9 m/s at t = 1 ms"], marks
    lo, hi = a.get_ylim()
    assert hi < 1.0 and lo < v.min() and hi > v.max()
    b.plot(t, v)
    before = b.get_ylim()
    assert plots.robust_ylim(b, t, {"v": v}, "m/s") == [] and b.get_ylim() == before
    plt.close(fig)


def test_sweep_figure_carries_the_command_maps_each_sample_and_a_full_table(tmp_path):
    write(tmp_path)
    out = hs(["sweep", "short", "--file", "short.toml", "--vary", "plant.kl=100000:200000",
              "--vary", "controller.lambda=60:120", "--samples", "8", "--quiet", "--out", "sw"], tmp_path)
    assert out.returncode == 0, out.stderr
    meta = png_text(tmp_path / "sw" / "sweep.png")
    assert meta["Description"].startswith("command: hydraulic-servo sweep short --file short.toml"), meta
    assert "Ts5% (each sample)" in meta["Axes"] and "mean per cell" not in meta["Axes"], meta["Axes"]
    lines = (tmp_path / "sw" / "summary.md").read_text().splitlines()
    start = lines.index("## Quantiles of the successful runs")
    table = [ln for ln in lines[start:] if ln.startswith("|")]
    table = table[:next(i for i, ln in enumerate(table) if ln.startswith("| paper")) + 1]
    cells = {ln.count("|") for ln in table}
    assert len(table) == 6 and cells == {table[0].count("|")}, table  # head, rule, 3 quantiles, paper
    assert "| paper | 0.350 | 1.5 |" in table[-1]


def test_bode_and_limits_figures_carry_the_command(tmp_path):
    out = hs(["linearize", "--set", "kl=140000", "--out", "lin"], tmp_path)
    assert out.returncode == 0, out.stderr
    assert png_text(tmp_path / "lin" / "bode.png")["Description"] == (
        "command: hydraulic-servo linearize --set kl=140000 --out lin")
    out = hs(["limits", "--out", "lim"], tmp_path)
    assert out.returncode == 0, out.stderr
    for png in ("stroke_end.png", "cavitation_start.png", "still_start.png"):
        assert png_text(tmp_path / "lim" / png)["Description"] == "command: hydraulic-servo limits --out lim"


# --- simulate_ssp with progress ------------------------------------------------------

def test_simulate_ssp_reports_each_tenth_and_gives_the_same_result(tmp_path):
    import numpy as np
    from fmpy.ssp import simulation

    from cosim import scenarios, ssp

    out = hs(["ssp", "--out", "res"], tmp_path)
    assert out.returncode == 0, out.stderr
    archive = tmp_path / "res" / ssp.ARCHIVE
    sc = scenarios.select(scenarios.load(), [ssp.SSP_SCENARIO])[0]
    inner = simulation.do_step
    lines = []
    with_progress = ssp.simulate_fmpy(archive, sc, stop_time=0.01, progress=lines.append)
    assert simulation.do_step is inner  # fmpy is left as it was
    assert [ln.split()[1] for ln in lines] == [str(10 * k) for k in range(1, 11)], lines
    assert lines[-1].startswith("simulate_ssp: 100 %  t = 0.010 s"), lines
    plain = ssp.simulate_fmpy(archive, sc, stop_time=0.01)
    assert np.array_equal(with_progress["plant.y"], plain["plant.y"])


# --- messages in the user's own words ----------------------------------------------

def test_a_bad_step_is_refused_in_the_words_the_user_gave_it(tmp_path):
    write(tmp_path)
    for args, start in ((["--step", "-1e-5"], "cosim: --step -1e-5 is --set step=-1e-5: step (communication "
                                              "step h [s]) must be > 0"),
                        (["--step=abc"], "cosim: --step abc is --set step=abc: step (communication step h [s]) "
                                         "takes a finite"),
                        (["--set", "step=0"], "cosim: --set step=0: step (communication step h [s]) must be > 0")):
        out = run_file(tmp_path, "short.toml", *args, "--out", "res")
        assert out.returncode == 2 and out.stderr.startswith(start), (args, out.stderr)
        assert len(out.stderr.strip().splitlines()) == 1
    assert not (tmp_path / "res").exists()
