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
