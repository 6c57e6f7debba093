"""`results/hydraulic_servo_loop.ssp`: an SSP 1.0 archive of the closed loop.

The archive holds `SystemStructure.ssd`, both FMUs and the scenario's fmpy
parameter set (`<scenario>.ssv`, see below) under `resources/`. The
SSD declares the connections plant.{y, v, P1, P2} -> controller.{y, v, P1, P2}
and controller.u -> plant.u, and binds, inline (ssd:ParameterBindings with an
ssv:ParameterSet), the parameters of one scenario (default: scenario 5,
`realizable_sign`), including the constant inputs d (plant) and y_ref
(controller). Enumeration parameters are bound as ssv:Integer with the item's
value, because libcosim's SSV parser aborts on ssv:Enumeration (OMSimulator's
own SSP export writes them the same way).

Two vendor annotations say which master to use, each read by its tool and
ignored by the others: the OSP fixed-step algorithm on the DefaultExperiment
(libcosim; base step = the scenario's step), and OMSimulator's fixed-step
master on the System (`org.openmodelica`: `oms:FixedStepMaster` with
`stepSize`; OMSimulator 2.1 takes the system type only from this annotation
and cannot import the archive without it). The stop time is the
DefaultExperiment's `stopTime`; OMSimulator's command line overrides it with
its own default (`--stopTime=1`), so pass `--stopTime=3` there.

fmpy's `simulate_ssp` (0.3.32) applies no binding of the SSD: it sets only
the ParameterSet given as its `parameter_set` argument, whose names are
`<component>.<variable>`. The archive therefore also carries the same values
in that form, `resources/<scenario>.ssv` (not referenced by the SSD, so the
other masters do not apply them twice); `simulate_fmpy` passes it.

Coupling delay. libcosim's fixed-step algorithm steps all FMUs from t_k to
t_k + h (in parallel) and only then transfers outputs to the connected
inputs. The controller's u is direct feedthrough, but libcosim reads it right
after the controller's doStep, before the new plant outputs reach the
controller, so during [t_k, t_k + h] the plant integrates with the u computed
from y_{k-1}, v_{k-1}, P1_{k-1}, P2_{k-1} (the initialization iterations do
give u_0 from y_0). In other words the controller->plant path is one
communication step (h = 10 us) late, a Jacobi coupling, where the fmpy runner
is Gauss-Seidel (u_k from y_k). `cosim.runner.simulate(..., coupling="jacobi")`
reproduces libcosim's order exactly; `tests/test_ssp.py` measures libcosim
against both.

libcosim also ignores FMI 2.0 Enumeration variables (it warns "Enumeration
variable type not supported" and drops them from the model, so neither the
SSP's bindings nor `integer_initial_value` reach them); `simulate_libcosim`
therefore runs a copy whose modelDescription.xml files declare them Integer
(`libcosim_variant`).
"""

from __future__ import annotations

import os
import pathlib
import re
import tempfile
import time
import zipfile
from xml.sax.saxutils import quoteattr

from fmpy import read_model_description

from .runner import FMUS, enum_value
from .scenarios import Scenario

ARCHIVE = "hydraulic_servo_loop.ssp"
SSP_SCENARIO = "realizable_sign"
PLANT_TO_CONTROLLER = ["y", "v", "P1", "P2"]
RESOURCE = {"plant": "resources/HydraulicServo.fmu", "controller": "resources/IntegralSMC.fmu"}
OMS_NS = "https://raw.githubusercontent.com/OpenModelica/OMSimulator/master/schema/oms.xsd"


def ssv_resource(sc: Scenario) -> str:
    """Archive path of the fmpy parameter set of scenario `sc`."""
    return f"resources/{sc.name}.ssv"


def bindings(sc: Scenario, fmus=None) -> dict[str, dict[str, tuple[str, object]]]:
    """{component: {name: (ssv type, value)}} for scenario `sc`, checked against
    the FMUs' model descriptions; Enumeration items become their integer values."""
    fmus = {**FMUS, **(fmus or {})}
    values = {"plant": {**sc.plant, "d": sc.d}, "controller": {**sc.controller, "y_ref": sc.y_ref}}
    out = {}
    for comp, vals in values.items():
        md = read_model_description(str(fmus[comp]))
        variables = {v.name: v for v in md.modelVariables}
        out[comp] = {}
        for name, value in vals.items():
            if name not in variables:
                raise KeyError(f"{comp} FMU has no variable {name!r}")
            v = variables[name]
            if v.type == "Real":
                out[comp][name] = ("Real", float(value))
            elif v.type in ("Integer", "Enumeration"):
                out[comp][name] = ("Integer", enum_value(v, value) if isinstance(value, str) else int(value))
            elif v.type == "Boolean":
                out[comp][name] = ("Boolean", "true" if value else "false")
            else:
                out[comp][name] = ("String", str(value))
    return out


def _connector(name, kind):
    return f'        <ssd:Connector name="{name}" kind="{kind}"><ssc:Real/></ssd:Connector>'


def system_structure(sc: Scenario, fmus=None) -> str:
    """The SystemStructure.ssd text for scenario `sc`."""
    conns = {
        "plant": [_connector("u", "input")] + [_connector(n, "output") for n in PLANT_TO_CONTROLLER],
        "controller": [_connector(n, "input") for n in PLANT_TO_CONTROLLER] + [_connector("u", "output")],
    }
    elements = []
    for comp, params in bindings(sc, fmus).items():
        plist = "\n".join(
            f"                <ssv:Parameter name={quoteattr(n)}><ssv:{t} value={quoteattr(repr(v) if t == 'Real' else str(v))}/>"
            f"</ssv:Parameter>" for n, (t, v) in params.items())
        elements.append(f"""      <ssd:Component name="{comp}" type="application/x-fmu-sharedlibrary" source="{RESOURCE[comp]}">
        <ssd:Connectors>
{chr(10).join(conns[comp])}
        </ssd:Connectors>
        <ssd:ParameterBindings>
          <ssd:ParameterBinding>
            <ssd:ParameterValues>
              <ssv:ParameterSet version="1.0" name="{sc.name}">
                <ssv:Parameters>
{plist}
                </ssv:Parameters>
              </ssv:ParameterSet>
            </ssd:ParameterValues>
          </ssd:ParameterBinding>
        </ssd:ParameterBindings>
      </ssd:Component>""")
    connections = [f'      <ssd:Connection startElement="plant" startConnector="{n}" '
                   f'endElement="controller" endConnector="{n}"/>' for n in PLANT_TO_CONTROLLER]
    connections.append('      <ssd:Connection startElement="controller" startConnector="u" '
                       'endElement="plant" endConnector="u"/>')
    return f"""<?xml version="1.0" encoding="UTF-8"?>
<ssd:SystemStructureDescription version="1.0" name="hydraulic_servo_loop"
    xmlns:ssd="http://ssp-standard.org/SSP1/SystemStructureDescription"
    xmlns:ssc="http://ssp-standard.org/SSP1/SystemStructureCommon"
    xmlns:ssv="http://ssp-standard.org/SSP1/SystemStructureParameterValues"
    xmlns:osp="http://opensimulationplatform.com/SSP/OSPAnnotations"
    xmlns:oms="{OMS_NS}">
  <ssd:System name="loop" description={quoteattr(f"Hydraulic servo and integral SMC, scenario {sc.name}: {sc.title}")}>
    <ssd:Elements>
{chr(10).join(elements)}
    </ssd:Elements>
    <ssd:Connections>
{chr(10).join(connections)}
    </ssd:Connections>
    <ssd:Annotations>
      <ssc:Annotation type="org.openmodelica">
        <oms:Annotations>
          <oms:SimulationInformation>
            <oms:FixedStepMaster description="oms-ma" stepSize="{sc.step!r}"/>
          </oms:SimulationInformation>
        </oms:Annotations>
      </ssc:Annotation>
    </ssd:Annotations>
  </ssd:System>
  <ssd:DefaultExperiment startTime="0" stopTime="{sc.stop_time!r}">
    <ssd:Annotations>
      <ssc:Annotation type="com.opensimulationplatform">
        <osp:Algorithm><osp:FixedStepAlgorithm baseStepSize="{sc.step!r}"/></osp:Algorithm>
      </ssc:Annotation>
    </ssd:Annotations>
  </ssd:DefaultExperiment>
</ssd:SystemStructureDescription>
"""


def parameter_values(sc: Scenario, fmus=None) -> str:
    """The scenario's bindings as one SSV ParameterSet with `<component>.<name>`
    names: the form fmpy's `simulate_ssp(parameter_set=...)` applies."""
    rows = []
    for comp, params in bindings(sc, fmus).items():
        for n, (t, v) in params.items():
            value = repr(v) if t == "Real" else str(v)
            rows.append(f'    <ssv:Parameter name={quoteattr(f"{comp}.{n}")}>'
                        f'<ssv:{t} value={quoteattr(value)}/></ssv:Parameter>')
    return f"""<?xml version="1.0" encoding="UTF-8"?>
<ssv:ParameterSet version="1.0" name="{sc.name}"
    xmlns:ssv="http://ssp-standard.org/SSP1/SystemStructureParameterValues">
  <ssv:Parameters>
{chr(10).join(rows)}
  </ssv:Parameters>
</ssv:ParameterSet>
"""


def build(sc: Scenario, out_dir="results", fmus=None) -> pathlib.Path:
    """Writes `out_dir/hydraulic_servo_loop.ssp` (atomically) and returns its path."""
    out = pathlib.Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    path = out / ARCHIVE
    fmus = {**FMUS, **(fmus or {})}
    ssd = system_structure(sc, fmus)
    fd, tmp = tempfile.mkstemp(dir=out, suffix=".ssp.part")
    os.close(fd)
    with zipfile.ZipFile(tmp, "w", zipfile.ZIP_DEFLATED) as z:
        z.writestr("SystemStructure.ssd", ssd)
        z.writestr(ssv_resource(sc), parameter_values(sc, fmus))
        for comp, arc in RESOURCE.items():
            z.write(fmus[comp], arc)
    os.chmod(tmp, 0o644)
    os.replace(tmp, path)
    return path


def libcosim_variant(ssp_path, work_dir) -> pathlib.Path:
    """Extracts the SSP into `work_dir` for libcosim and returns that directory.

    libcosim drops FMI 2.0 Enumeration variables from the models it loads, so
    the SSP's law/switching/feedback/discretization bindings would be ignored (with a
    warning). In the extracted copy, each FMU's modelDescription.xml declares
    its Enumeration variables as Integer; the binary is unchanged (FMI 2.0 sets
    both with fmi2SetInteger) and so is the GUID. The archive itself is not
    modified.
    """
    work = pathlib.Path(work_dir)
    with zipfile.ZipFile(ssp_path) as z:
        z.extractall(work)
    for fmu in RESOURCE.values():
        path = work / fmu
        with zipfile.ZipFile(path) as z:
            entries = {i.filename: z.read(i) for i in z.infolist()}
        md = entries["modelDescription.xml"].decode()
        entries["modelDescription.xml"] = re.sub(r'<Enumeration declaredType="[^"]*"', "<Integer", md).encode()
        with zipfile.ZipFile(path, "w", zipfile.ZIP_DEFLATED) as z:
            for name, data in entries.items():
                z.writestr(name, data)
    return work


def simulate_libcosim(ssp_path, sc: Scenario, signals=("y",), work_dir=None):
    """Runs the SSP with libcosimpy's fixed-step master (step = sc.step) to
    sc.stop_time; returns (t, {name: plant output samples}).

    Runs `libcosim_variant` of the archive (in `work_dir`, or a temporary
    directory) with the SSD's fixed step. The samples are the plant's outputs
    at t_0 .. t_n, like `cosim.runner.simulate`'s.
    """
    import numpy as np
    from libcosimpy.CosimEnums import CosimVariableType
    from libcosimpy.CosimExecution import CosimExecution
    from libcosimpy.CosimLogging import CosimLogLevel, log_output_level
    from libcosimpy.CosimObserver import CosimObserver

    log_output_level(CosimLogLevel.WARNING)
    with tempfile.TemporaryDirectory() as tmp:
        work = libcosim_variant(ssp_path, work_dir or tmp)
        md = read_model_description(str(work / RESOURCE["plant"]))
        vr = {v.name: v.valueReference for v in md.modelVariables}
        n = sc.n_steps
        ex = CosimExecution.from_ssp_file(str(work))  # step: the SSD's OSP annotation
        plant = ex.slave_index_from_instance_name("plant")
        obs = CosimObserver.create_time_series(buffer_size=n + 10)
        ex.add_observer(obs)
        for s in signals:
            obs.start_time_series(plant, vr[s], CosimVariableType.REAL)
        if not ex.simulate_until(round(sc.stop_time * 1e9)):
            raise RuntimeError(f"libcosim: simulate_until({sc.stop_time}) failed")
        out, t = {}, None
        for s in signals:
            # libcosimpy trims a sample per step number 0 it returns, i.e. the
            # last one when reading from step 0: read step n on its own.
            t0, _, v0 = obs.time_series_real_samples(plant, vr[s], from_step=0, sample_count=n + 1)
            t1, _, v1 = obs.time_series_real_samples(plant, vr[s], from_step=n, sample_count=1)
            out[s], t = np.asarray(v0[:n] + v1), np.asarray(t0[:n] + t1) * 1e-9
        del ex, obs
    return t, out


def simulate_fmpy(ssp_path, sc: Scenario, stop_time=None, progress=None):
    """Runs the SSP with fmpy's `simulate_ssp` (step = sc.step, to `stop_time`,
    default sc.stop_time), applying the archive's `resources/<scenario>.ssv`;
    returns fmpy's structured result (columns `time`, `plant.y`, ...).
    `progress` (a function of one line, e.g. print), if given, hears of every
    tenth of the run: simulate_ssp itself prints nothing while it runs
    (7.6 s for scenario 5's 3 s at 1e-5 s, measured once on a shared 2 vCPU
    machine).

    fmpy's master initializes every connector to 0 and steps the FMUs one
    after the other, transferring outputs after all have stepped: the plant
    sees u one communication step late (as in libcosim), and the controller's
    first step sees y = v = P1 = P2 = 0.
    """
    from fmpy.ssp.simulation import simulate_ssp
    from fmpy.ssp.ssd import read_ssv

    parameter_set = read_ssv(str(ssp_path), resource=ssv_resource(sc))
    stop = sc.stop_time if stop_time is None else stop_time
    with _stepping_reported(stop, progress):
        return simulate_ssp(str(ssp_path), start_time=0.0, step_size=sc.step, stop_time=stop,
                            parameter_set=parameter_set)


class _stepping_reported:
    """Within it, fmpy's SSP master reports each tenth of the time to `stop`
    to `progress`: its loop calls the module's `do_step(component, time,
    step)` once per component and step, which this wraps (and restores on
    leaving). Without `progress`, nothing changes."""

    def __init__(self, stop: float, progress):
        self.stop, self.progress = stop, progress

    def __enter__(self):
        if self.progress is None:
            return self
        from fmpy.ssp import simulation

        self.module, self.inner = simulation, simulation.do_step
        wall0, marks = time.perf_counter(), iter(range(1, 11))
        state = {"next": next(marks)}

        def do_step(component, t, h):
            out = self.inner(component, t, h)
            if state["next"] is not None and t + h >= state["next"] * self.stop / 10 - 1e-12 * self.stop:
                self.progress(f"simulate_ssp: {10 * state['next']:3d} %  t = {t + h:.3f} s  "
                              f"({time.perf_counter() - wall0:.1f} s)")
                state["next"] = next(marks, None)
            return out

        simulation.do_step = do_step
        return self

    def __exit__(self, *exc):
        if self.progress is not None:
            self.module.do_step = self.inner
        return False
