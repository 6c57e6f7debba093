"""The SSP archive of the loop (cosim.ssp), run with libcosimpy and compared
with the fmpy runner on scenario 5 (ISMC_realizable, lambda = 90, sign).

Coupling delay: libcosim's fixed-step master transfers outputs to inputs once
per step, after all FMUs have stepped, so the plant integrates [t_k, t_k + h]
with the u the controller computed from y_{k-1} (a Jacobi coupling), one
communication step (10 us) later than in the fmpy runner (Gauss-Seidel: u_k
from y_k). The test measures libcosim against both:
- the fmpy runner as is: within 1e-3 m over the whole run (issue 5);
- the fmpy runner with coupling="jacobi" (libcosim's order): within 1e-9 m,
  i.e. the one-step delay accounts for the whole difference.
"""

import xml.etree.ElementTree as ET
import zipfile

import numpy as np
import pytest

from cosim import runner, scenarios, ssp

NS = {"ssd": "http://ssp-standard.org/SSP1/SystemStructureDescription",
      "ssv": "http://ssp-standard.org/SSP1/SystemStructureParameterValues"}


@pytest.fixture(scope="module")
def scenario():
    (sc,) = scenarios.select(scenarios.load(), [ssp.SSP_SCENARIO])
    return sc


@pytest.fixture(scope="module")
def archive(tmp_path_factory, scenario):
    return ssp.build(scenario, tmp_path_factory.mktemp("ssp"))


def test_archive_structure(archive, scenario):
    with zipfile.ZipFile(archive) as z:
        assert set(z.namelist()) == {"SystemStructure.ssd", *ssp.RESOURCE.values()}
        root = ET.fromstring(z.read("SystemStructure.ssd"))
    assert root.get("version") == "1.0"
    conns = {(c.get("startElement"), c.get("startConnector"), c.get("endElement"), c.get("endConnector"))
             for c in root.iterfind(".//ssd:Connection", NS)}
    assert conns == {("plant", n, "controller", n) for n in ("y", "v", "P1", "P2")} | {
        ("controller", "u", "plant", "u")}
    bound = {}
    for comp in root.iterfind(".//ssd:Component", NS):
        for p in comp.iterfind(".//ssd:ParameterValues/ssv:ParameterSet/ssv:Parameters/ssv:Parameter", NS):
            (value,) = list(p)
            bound[comp.get("name"), p.get("name")] = value.get("value")
    assert bound["plant", "kl"] == "150000.0" and bound["plant", "d"] == "0.1"
    assert bound["controller", "law"] == "5" and bound["controller", "switching"] == "1"
    assert float(bound["controller", "lambda"]) == 90.0 and bound["controller", "y_ref"] == "0.2"


def test_archive_validates_against_ssp_schema(archive):
    from fmpy.ssp.ssd import read_ssd  # validates SystemStructure.ssd against the SSP 1.0 XSD

    ssd = read_ssd(str(archive), validate=True)
    assert [(e.name, e.source) for e in ssd.system.elements] == [
        ("plant", ssp.RESOURCE["plant"]), ("controller", ssp.RESOURCE["controller"])]


@pytest.fixture(scope="module")
def compared(archive, scenario):
    t, lc = ssp.simulate_libcosim(archive, scenario, ("y",))
    rows = {c: runner.run_many([scenario], keep_data=True, progress=False, coupling=c)[0]
            for c in ("gauss_seidel", "jacobi")}
    for r in rows.values():
        assert not r["error"], r["error"]
    return t, lc["y"], {c: r["run"] for c, r in rows.items()}


def test_libcosim_time_grid(compared, scenario):
    t, y, _ = compared
    assert len(t) == scenario.n_steps + 1
    assert np.allclose(t, np.arange(len(t)) * scenario.step, rtol=0, atol=1e-12)


def test_libcosim_matches_fmpy(compared):
    t, y, runs = compared
    dy = np.max(np.abs(y - runs["gauss_seidel"]["y"]))
    print(f"\nmax |y_libcosim - y_fmpy| = {dy:.3e} m (fmpy Gauss-Seidel, u_k from y_k)")
    assert dy <= 1e-3, f"max |dy| = {dy:.3e} m"


def test_libcosim_delay_is_one_step(compared):
    t, y, runs = compared
    dy = np.max(np.abs(y - runs["jacobi"]["y"]))
    print(f"\nmax |y_libcosim - y_fmpy_jacobi| = {dy:.3e} m (u one step late, as in libcosim)")
    assert dy <= 1e-9, f"max |dy| = {dy:.3e} m"
