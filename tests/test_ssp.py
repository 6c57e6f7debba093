"""The SSP archive of the loop (cosim.ssp), run with libcosimpy and compared
with the fmpy runner on scenario 5 (ISMC_realizable, lambda = 90, sign).

Coupling delay: libcosim's fixed-step master transfers outputs to inputs once
per step, after all FMUs have stepped, so the plant integrates [t_k, t_k + h]
with the u the controller computed from y_{k-1} (a Jacobi coupling), one
communication step (10 us) later than in the fmpy runner (Gauss-Seidel: u_k
from y_k). The test measures libcosim against both:
- the fmpy runner as is: within 1e-3 m over the whole run;
- the fmpy runner with coupling="jacobi" (libcosim's order): within 1e-9 m,
  i.e. the one-step delay accounts for the whole difference.

fmpy's `simulate_ssp` runs the same archive with the parameter set it
carries for fmpy; its master is Jacobi too and starts every connector at 0,
so the result differs from the runner's by that coupling order: the test
asks for v(end) = -d and Ts5% within 1 ms of the runner's.

OMSimulator is not installable here: its annotation is checked against the
SSP 1.0 schema (fmpy's copy of the XSDs) and the element and attribute names
OMSimulator 2.1 reads.
"""

import xml.etree.ElementTree as ET
import zipfile

import numpy as np
import pytest

from cosim import runner, scenarios, ssp

NS = {"ssd": "http://ssp-standard.org/SSP1/SystemStructureDescription",
      "ssc": "http://ssp-standard.org/SSP1/SystemStructureCommon",
      "ssv": "http://ssp-standard.org/SSP1/SystemStructureParameterValues",
      "osp": "http://opensimulationplatform.com/SSP/OSPAnnotations",
      "oms": ssp.OMS_NS}


@pytest.fixture(scope="module")
def scenario():
    (sc,) = scenarios.select(scenarios.load(), [ssp.SSP_SCENARIO])
    return sc


@pytest.fixture(scope="module")
def archive(tmp_path_factory, scenario):
    return ssp.build(scenario, tmp_path_factory.mktemp("ssp"))


def test_archive_structure(archive, scenario):
    with zipfile.ZipFile(archive) as z:
        assert set(z.namelist()) == {"SystemStructure.ssd", *ssp.RESOURCE.values(),
                                     ssp.ssv_resource(scenario)}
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


def test_omsimulator_and_osp_annotations(archive, scenario):
    """OMSimulator 2.1 takes the system type from <ssc:Annotation
    type="org.openmodelica"> on the System (oms:Annotations /
    oms:SimulationInformation / oms:FixedStepMaster, description "oms-ma",
    stepSize); the stop time is the DefaultExperiment's. libcosim's OSP
    annotation stays on the DefaultExperiment."""
    with zipfile.ZipFile(archive) as z:
        root = ET.fromstring(z.read("SystemStructure.ssd"))
    system = root.find("ssd:System", NS)
    (oms,) = [a for a in system.findall("ssd:Annotations/ssc:Annotation", NS)
              if a.get("type") == "org.openmodelica"]
    (master,) = oms.findall("oms:Annotations/oms:SimulationInformation/oms:FixedStepMaster", NS)
    assert master.get("description") == "oms-ma"
    assert float(master.get("stepSize")) == scenario.step
    # The SSD schema puts a System's Annotations after its Connections.
    assert [c.tag.split("}")[1] for c in system][-2:] == ["Connections", "Annotations"]
    exp = root.find("ssd:DefaultExperiment", NS)
    assert float(exp.get("startTime")) == 0.0 and float(exp.get("stopTime")) == scenario.stop_time
    (osp,) = exp.findall("ssd:Annotations/ssc:Annotation", NS)
    assert osp.get("type") == "com.opensimulationplatform"
    (algo,) = osp.findall("osp:Algorithm/osp:FixedStepAlgorithm", NS)
    assert float(algo.get("baseStepSize")) == scenario.step


def test_fmpy_parameter_set_equals_the_ssd_bindings(archive):
    """The archive's SSV (validated by fmpy against the SSP 1.0 XSD) holds the
    SSD's component bindings, named <component>.<variable>."""
    from fmpy.ssp.ssd import read_ssd, read_ssv

    ssd = read_ssd(str(archive), validate=True)
    inline = {}
    for comp in ssd.system.elements:
        for b in comp.parameterBindings:
            for ps in b.parameterValues:
                inline.update({f"{comp.name}.{p.name}": (p.type, p.value) for p in ps.parameters})
    (sc,) = scenarios.select(scenarios.load(), [ssp.SSP_SCENARIO])
    ps = read_ssv(str(archive), resource=ssp.ssv_resource(sc), validate=True)
    assert {p.name: (p.type, p.value) for p in ps.parameters} == inline
    assert inline["plant.d"] == ("Real", "0.1") and inline["controller.law"] == ("Integer", "5")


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


def test_fmpy_simulate_ssp_applies_the_bindings(archive, scenario, compared):
    """fmpy's simulate_ssp on the archive: d and the controller settings are
    applied (v(end) = -d = -0.1 m/s at rest), and Ts5% is within 1 ms of the
    runner's (the coupling-order difference)."""
    from cosim.metrics import settling_time

    res = ssp.simulate_fmpy(archive, scenario)
    t, y, v = res["time"], res["plant.y"], res["plant.v"]
    assert t[-1] >= scenario.stop_time - 2 * scenario.step
    assert abs(v[-1] + scenario.d) <= 1e-3, v[-1]
    ts, settled = settling_time(t, y, scenario.y_ref)
    ref = compared[2]["gauss_seidel"]
    ts_ref, _ = settling_time(ref["t"], ref["y"], scenario.y_ref)
    print(f"\nfmpy simulate_ssp: v(end) = {v[-1]:.6f} m/s, Ts5% = {ts:.5f} s (runner {ts_ref:.5f} s)")
    assert settled and abs(ts - ts_ref) <= 1e-3, (ts, ts_ref)
