"""`results/summary.md`: the metrics table next to the paper's figures, and a
plain-language list of where the model disagrees with the paper."""

from __future__ import annotations

import os
import pathlib
import platform
import re

from . import scenarios

# A measured value disagrees with the paper's when it differs by more than:
TS_MARGIN_ABS, TS_MARGIN_REL = 0.05, 0.10  # max(0.05 s, 10 % of the paper's Ts5%)
OVERSHOOT_MARGIN = 0.05  # 5 percentage points of y_ref
SSE_MARGIN = 0.01  # 1 percentage point of y_ref
SWING_LIMIT = 0.01  # a run has settled only if y swings by less than 1 % of y_ref over its last 0.5 s
SWING_WINDOW = 0.5  # s: that last part of the run (cosim.metrics.swing)


def _pct(x, digits=2):
    return "–" if x is None else f"{100 * x:.{digits}f}"


def unsettled(r) -> str:
    """Why the run of row `r` did not settle ("" if it did): y ends outside
    the ±5 % band, or still swings by SWING_LIMIT of y_ref or more."""
    m, sc = r["metrics"], r["scenario"]
    if not m["settled"]:
        return f"y ends outside the ±5 % band of y_ref at {sc.stop_time:g} s"
    swing = m.get("y_swing", 0.0)
    if swing >= SWING_LIMIT * abs(sc.y_ref):
        return (f"y still swings by {1e3 * swing:.2f} mm over the last 0.5 s "
                f"(≥ {_pct(SWING_LIMIT, 0)} % of y_ref)")
    return ""


def too_short(r) -> str:
    """Why the run of row `r` is too short to judge whether y settles ("" if
    it is long enough). Long enough: y reaches the ±5 % band at t_band and
    the run lasts at least 2 × t_band and SWING_WINDOW past it (so that the
    last SWING_WINDOW, where the swing is measured, follows the approach);
    or y never reaches the band, but holds still outside it over the last
    SWING_WINDOW of a run of at least 2 × SWING_WINDOW."""
    m, sc = r["metrics"], r["scenario"]
    t_band = r.get("t_band")
    if t_band is None:  # a row without it (run by another master): judged as before
        return ""
    stop = sc.stop_time
    if t_band == t_band:  # not NaN
        need = max(2 * t_band, t_band + SWING_WINDOW)
        if stop >= need - 1e-12:
            return ""
        return (f"y first reaches the ±5 % band at {t_band:.3g} s, and the run, {stop:g} s long, "
                f"ends before {need:.3g} s (2 × that, and {SWING_WINDOW:g} s past it)")
    still = m.get("y_swing", 0.0) < SWING_LIMIT * abs(sc.y_ref)
    if still and stop >= 2 * SWING_WINDOW - 1e-12:
        return ""
    return (f"y has not reached the ±5 % band of y_ref by the end of the run, {stop:g} s"
            + ("" if still else ", and is still moving"))


def _ts(r):
    m = r["metrics"]
    if too_short(r):
        return "– (too short to judge)"
    return f"{m['ts5']:.3f}" if not unsettled(r) else f"> {m['ts5']:.2f} (did not settle)"


def _paper(sc) -> dict:
    """The paper's values a row is compared with: none for an overridden run."""
    return sc.paper if sc.compared else {}


def kinds(warnings) -> list[tuple[str, str, int, str]]:
    """(role, status, count, first message) per kind of FMU message, in
    order of first appearance; a kind is the message with its numbers blanked."""
    from .fmu import STATUS

    seen: dict = {}
    for role, status, category, text in warnings:
        key = (role, status, category, re.sub(r"[-+]?\d[\d.]*(e[-+]?\d+)?", "#", text))
        if key in seen:
            seen[key][2] += 1
        else:
            seen[key] = [role, STATUS.get(status, str(status)), 1, text]
    return [tuple(v) for v in seen.values()]


def table(rows) -> str:
    """The summary table as Markdown."""
    head = ("| # | scenario | name | h [s] | SSE % | paper | Ts5% [s] | paper | overshoot % | paper "
            "| v ripple [mm/s] | u std [mA] | P1 range [bar] | P2 range [bar] | plant steps/s "
            "| plant RHS/s | FMU warnings | cavitation events | wall [s] |")
    lines = [head, "|" + "---|" * (head.count("|") - 1)]
    for i, r in enumerate(rows, 1):
        sc = r["scenario"]
        if r["error"]:
            lines.append(f"| {i} | {sc.label} | `{sc.name}` | {sc.step:g} | FAILED: {r['error'].splitlines()[0]} |"
                         + " |" * 14)
            continue
        m, p = r["metrics"], _paper(sc)
        cav = "–" if r.get("cavitation_events") is None else str(r["cavitation_events"])
        ts_paper = f"{p['ts5']:.2f}" if "ts5" in p else "–"
        lines.append(
            f"| {i} | {sc.label} | `{sc.name}` | {sc.step:g} | {_pct(m['sse'])} | {_pct(p.get('sse'), 1)} | {_ts(r)} "
            f"| {ts_paper} | {_pct(m['overshoot'], 1)} | {_pct(p.get('overshoot'), 1)} "
            f"| {1e3 * m['v_ripple']:.2f} | {1e3 * m['u_std']:.2f} "
            f"| {m['P1_min'] / 1e5:.1f} – {m['P1_max'] / 1e5:.1f} "
            f"| {m['P2_min'] / 1e5:.1f} – {m['P2_max'] / 1e5:.1f} "
            f"| {m['plant_steps_per_s']:.0f} | {m['plant_rhs_per_s']:.0f} | {len(r.get('warnings', []))} "
            f"| {cav} | {m['wall']:.2f} |")
    return "\n".join(lines)


def disagreements(rows) -> list[str]:
    """One plain-language sentence per scenario that is outside the margins."""
    out = []
    for i, r in enumerate(rows, 1):
        sc = r["scenario"]
        if r["error"]:
            out.append(f"- **{i}. {sc.name}** did not run: {r['error'].splitlines()[0]}")
            continue
        m, p, diffs = r["metrics"], _paper(sc), []
        short = too_short(r)
        why = short or unsettled(r)
        if short:
            diffs.append(f"is too short to judge whether y settles: {short}")
        elif why:
            diffs.append(f"did not settle: {why}"
                         + (f" (paper: Ts5% = {p['ts5']:.2f} s)" if "ts5" in p else ""))
        if short and not sc.overrides:
            out.append(f"- **{i}. {sc.name}** ({sc.title}) {diffs[0]}; it is not compared with the paper.")
            continue
        if sc.overrides:
            out.append(f"- **{i}. {sc.stem}** is not compared with the paper: it sets "
                       f"{scenarios.overrides_text(sc.overrides)} on top of scenario `{sc.name}`"
                       + (f"; it {diffs[0]}." if diffs else "."))
            continue
        if "ts5" in p:
            margin = max(TS_MARGIN_ABS, TS_MARGIN_REL * p["ts5"])
            if not why and abs(m["ts5"] - p["ts5"]) > margin:
                word = "later" if m["ts5"] > p["ts5"] else "earlier"
                diffs.append(f"settles {word}: Ts5% = {m['ts5']:.3f} s against the paper's "
                             f"{p['ts5']:.2f} s (margin ±{margin:.2f} s)")
        if "overshoot" in p and abs(m["overshoot"] - p["overshoot"]) > OVERSHOOT_MARGIN:
            diffs.append(f"overshoot {_pct(m['overshoot'], 1)} % against the paper's "
                         f"{_pct(p['overshoot'], 1)} % (margin ±{_pct(OVERSHOOT_MARGIN, 0)} points)")
        if "sse" in p and abs(m["sse"] - p["sse"]) > SSE_MARGIN:
            diffs.append(f"SSE {_pct(m['sse'])} % against the paper's {_pct(p['sse'], 1)} % "
                         f"(margin ±{_pct(SSE_MARGIN, 0)} point)")
        if not p and abs(m["sse"]) > 0.002 and not why:
            diffs.append(f"the paper gives no number; the model leaves an SSE of {_pct(m['sse'])} %")
        if diffs:
            reason = " ".join(sc.likely_reason.split())
            out.append(f"- **{i}. {sc.name}** ({sc.title}): " + "; ".join(diffs) + "."
                       + (f" Likely reason: {reason}" if reason else ""))
    return out


def rerun_lines(rows, command: str) -> list[str]:
    """How to repeat the run: its command line, and whether the scenario file alone does."""
    tuned = sorted({scenarios.overrides_text(r["scenario"].overrides) for r in rows
                    if r["scenario"].overrides})
    out = [f"Command: `{command}`", ""] if command else []
    if tuned:
        out += [f"Set on the command line on top of each scenario: {'; '.join(tuned)}. "
                "These runs are not compared with the paper; the command above repeats them.", ""]
    else:
        out += ["A scenario is rerun by its name: `hydraulic-servo run --scenario NAME` "
                "(or `python -m cosim run --scenario NAME` from the repository).", ""]
    return out


def warning_lines(rows) -> list[str]:
    """The section on the FMUs' messages of status Warning or worse, per scenario and kind."""
    out = ["## FMU warnings", "",
           "Messages the FMUs logged with status Warning or worse, once per kind (the message "
           "with its numbers blanked) and scenario, with how often each came.", ""]
    found = False
    for i, r in enumerate(rows, 1):
        for role, status, count, text in kinds(r.get("warnings", [])):
            found = True
            out.append(f"- **{i}. {r['scenario'].stem}**, {role} FMU, {status} ×{count}: {text}")
    return out + ([] if found else ["None."]) + [""]


def summary_markdown(rows, jobs, fmus=None, command: str = "", notes=()) -> str:
    """The whole of results/summary.md; `fmus` (role -> path, default the
    runner's) are the FMUs whose GUIDs it records, `command` the command
    line that ran it, `jobs` the processes it ran in."""
    from . import provenance
    from .runner import FMUS

    fmus = {**FMUS, **(fmus or {})}
    try:
        cpu = next(line.split(":", 1)[1].strip() for line in open("/proc/cpuinfo")
                   if line.startswith("model name"))
    except (OSError, StopIteration):
        cpu = platform.processor() or "unknown CPU"
    dis = disagreements(rows)
    sc0 = rows[0]["scenario"] if rows else None
    parts = [
        "# Closed-loop results (fmpy co-simulation)",
        "",
        *provenance.lines(fmus),
        "",
        *rerun_lines(rows, command),
        *[f"Note: {n.removeprefix('note: ')}" + "\n" for n in notes],
        (f"y_ref = {sc0.y_ref} m, d = {sc0.d:+g} m/s, plant kl = {sc0.plant.get('kl')} N/m, "
         f"controller kl = {sc0.controller.get('kl')} N/m, communication step h as listed, "
         f"{sc0.stop_time:g} s. " if sc0 else "")
        + "Ts5% is the last time |y − y_ref| > 5 % of y_ref; overshoot is "
        "(max y − y_ref)/y_ref; SSE is (y_ref − mean y over the last 0.5 s)/y_ref; "
        "v ripple is the std of v + d over t ≥ 1 s; u std is the std of u over the last "
        "second; plant steps/s and RHS/s are the plant "
        "integrator's accepted internal steps and right-hand-side evaluations per simulated "
        "second (outputs n_steps, n_rhs at the end); FMU warnings counts the FMUs' log messages "
        "of status Warning or worse (listed below), cavitation events the plant's "
        "n_cavitation_events at the end (excursions of P1 or P2 below 0 Pa). A run that did "
        f"not settle ends outside the ±5 % band, or has y swing by {_pct(SWING_LIMIT, 0)} % "
        "of y_ref or more over its last 0.5 s; a run shorter than twice the time y takes to first "
        "reach the band (or than 0.5 s past it) is too short to judge, and is not compared. "
        "Paper values as read in "
        "docs/paper-notes.md; nothing is tuned to match them.",
        "",
        table(rows),
        "",
        *[f"![{r['scenario'].name} against {r['scenario'].compare}]({f})"
          for r in rows for f in r.get("comparison", [])],
        "",
        f"Wall time per scenario: FMU instantiation and simulation (not figures), {jobs} parallel job(s) on "
        f"{os.cpu_count()} × {cpu}.",
        "",
        *warning_lines(rows),
        "## Where the model disagrees with the paper, and runs that did not settle",
        "",
        (f"Margins: Ts5% ±max({TS_MARGIN_ABS:g} s, {TS_MARGIN_REL:.0%}), overshoot "
         f"±{_pct(OVERSHOOT_MARGIN, 0)} points, SSE ±{_pct(SSE_MARGIN, 0)} point."),
        "",
        *(dis or ["Every scenario settled, within the margins of the paper's reported values."]),
        "",
    ]
    return "\n".join(parts)


def write_summary(rows, out_dir, jobs, fmus=None, command: str = "", notes=()) -> str:
    """Writes results/summary.md atomically and returns its text; `notes`
    are the command's notes (a --set the law does not read)."""
    text = summary_markdown(rows, jobs, fmus, command, notes)
    path = pathlib.Path(out_dir) / "summary.md"
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(path.name + ".part")
    tmp.write_text(text)
    os.replace(tmp, path)
    return text
