"""The FMI 3.0 archives dist/fmi3/*.fmu: fmpy's validation (the FMI 3.0 XSD
schema and its model checks), the flags fmpy reads, the variables and the
ModelStructure held against the FMI 2.0 archive of the same model, and the
archive's layout (FMI 3.0 section 2.5)."""

import ctypes
import pathlib
import re
import xml.etree.ElementTree as ET
import zipfile

import fmpy
import pytest
from fmpy import read_model_description, simulate_fmu
from fmpy.validation import validate_fmu

from conftest import PACKED, PACKED3, PLATFORMS, ROOT, SHIPPED

IDS = sorted(PACKED3)
# The value reference of `time`, FMI 3.0's one independent variable.
TIME_VR = 2**31 - 1
# The platform tuple FMI 3.0 names the binaries' directory by.
PLATFORM = fmpy.platform_tuple
# The functions fmi3Functions.h declares (fmpy's copy of the standard's header).
FMI3_FUNCTIONS = re.findall(
    r"^#define (fmi3\w+)\s+fmi3FullName\(",
    (pathlib.Path(fmpy.__file__).parent / "c-code" / "fmi3Functions.h").read_text(),
    re.M)


def _xml(path):
    with zipfile.ZipFile(path) as z:
        return ET.fromstring(z.read("modelDescription.xml"))


@pytest.mark.parametrize("ident", IDS)
def test_fmpy_validation_finds_no_problem(ident):
    assert validate_fmu(str(PACKED3[ident])) == []


def test_the_validation_reads_the_schema(tmp_path):
    """The control: a value the FMI 3.0 schema refuses is reported."""
    bad = tmp_path / "bad.fmu"
    with zipfile.ZipFile(PACKED3["Dahlquist"]) as z, zipfile.ZipFile(bad, "w") as out:
        for info in z.infolist():
            data = z.read(info)
            if info.filename == "modelDescription.xml":
                data = data.replace(b'canGetAndSetFMUState="true"', b'canGetAndSetFMUState="yes"')
            out.writestr(info, data)
    problems = validate_fmu(str(bad))
    assert any("canGetAndSetFMUState" in p for p in problems), problems


def test_fmi3_header_parsed():
    assert len(FMI3_FUNCTIONS) > 50
    assert {"fmi3InstantiateCoSimulation", "fmi3GetFloat64", "fmi3DoStep"} <= set(FMI3_FUNCTIONS)


@pytest.mark.parametrize("ident", IDS)
def test_flags_as_fmpy_reads_them(ident):
    md2 = read_model_description(PACKED[ident][1])
    md3 = read_model_description(PACKED3[ident])
    assert md3.fmiVersion == "3.0"
    assert md3.instantiationToken == md2.guid
    assert (md3.modelExchange is None) == (md2.modelExchange is None)
    root = _xml(PACKED3[ident])
    for name in ("ModelExchange", "CoSimulation"):
        fmi2 = getattr(md2, name[0].lower() + name[1:])
        fmi3 = getattr(md3, name[0].lower() + name[1:])
        if fmi3 is None:
            continue
        assert fmi3.modelIdentifier == ident
        assert (fmi3.needsExecutionTool, fmi3.canBeInstantiatedOnlyOncePerProcess) == (False, False)
        assert (fmi3.canGetAndSetFMUstate, fmi3.canSerializeFMUstate) == (True, True)
        # Directional and adjoint derivatives as FMI 2.0 declares the directional ones
        # (fmpy does not read FMI 3.0's providesDirectionalDerivatives).
        directional = fmi2.providesDirectionalDerivative
        assert fmi3.providesAdjointDerivatives == directional
        assert root.find(name).get("providesDirectionalDerivatives") == str(directional).lower()
        assert fmi3.providesEvaluateDiscreteStates is False
    if md3.modelExchange is not None:
        assert md3.modelExchange.needsCompletedIntegratorStep is True
    cs = md3.coSimulation
    assert cs.canHandleVariableCommunicationStepSize is True
    assert cs.maxOutputDerivativeOrder == 0
    assert (cs.providesIntermediateUpdate, cs.mightReturnEarlyFromDoStep,
            cs.canReturnEarlyAfterIntermediateUpdate, cs.hasEventMode) == (False,) * 4


def _structure(md):
    def unknowns(us):
        return [(u.variable.name, None if u.dependencies is None else [d.name for d in u.dependencies],
                 u.dependenciesKind) for u in us]
    return unknowns(md.outputs), unknowns(md.derivatives), unknowns(md.initialUnknowns)


@pytest.mark.parametrize("ident", IDS)
def test_variables_and_model_structure_as_fmi2(ident):
    md2 = read_model_description(PACKED[ident][1])
    md3 = read_model_description(PACKED3[ident])
    time = [v for v in md3.modelVariables if v.causality == "independent"]
    assert [(v.name, v.valueReference, v.type, v.variability, v.start, v.initial) for v in time] \
        == [("time", TIME_VR, "Float64", "continuous", None, None)]
    assert md3.modelVariables[0] is time[0]
    by_name = {v.name: v for v in md3.modelVariables}
    assert len(by_name) == len(md2.modelVariables) + 1
    types = {"Real": "Float64", "Integer": "Int32", "Boolean": "Boolean", "Enumeration": "Enumeration"}
    for v in md2.modelVariables:
        w = by_name[v.name]
        assert (w.valueReference, w.type) == (v.valueReference, types[v.type]), v.name
        assert (w.causality, w.variability, w.initial) == (v.causality, v.variability, v.initial)
        assert (w.unit, w.displayUnit, w.min, w.max, w.nominal) \
            == (v.unit, v.displayUnit, v.min, v.max, v.nominal), v.name
        assert w.start == v.start, v.name
        assert (w.derivative and w.derivative.name) == (v.derivative and v.derivative.name)
        if v.type == "Enumeration":
            assert w.declaredType.name == v.declaredType.name
            assert [(i.name, i.value) for i in w.declaredType.items] \
                == [(i.name, i.value) for i in v.declaredType.items]
    # fmpy resolves FMI 2.0's indices and FMI 3.0's value references alike.
    assert _structure(md3) == _structure(md2)
    # Every unknown declares its dependencies, dependencies="" where none.
    structure = _xml(PACKED3[ident]).find("ModelStructure")
    assert all("dependencies" in u.attrib for u in structure)


@pytest.mark.parametrize("ident", IDS)
def test_archive_layout(ident):
    so = f"binaries/{PLATFORM}/{ident}.so"
    binaries = [f"binaries/{p.fmi3}/{ident}{p.ext}" for p in PLATFORMS]
    entry, readme = "documentation/licenses/license.txt", "documentation/licenses/README.md"
    with zipfile.ZipFile(PACKED[ident][1]) as z2, zipfile.ZipFile(PACKED3[ident]) as z3:
        # FMI 2.0's entries, every platform's binary under FMI 3.0's platform
        # tuple, and the licences' entry point FMI 3.0 asks for first in licenses/.
        rest = [n for n in z2.namelist() if not n.startswith("binaries/")]
        expected = rest[:1] + binaries + rest[1:]
        expected.insert(expected.index("documentation/licenses/LICENSE-MIT"), entry)
        assert z3.namelist() == expected
        assert z3.read(so) == SHIPPED[ident].read_bytes()
        for p, name in zip(PLATFORMS, binaries):
            assert z3.read(name) == p.binary(ident).read_bytes(), name
            assert z3.getinfo(name).external_attr >> 16 & 0o777 == 0o755
        # The page and the notes are each version's own (tests/test_version_pages.py);
        # the rest of the documentation is FMI 2.0's.
        own = (entry, "documentation/binaries.md", "documentation/index.html", "documentation/model.md")
        for name in expected:
            if name.startswith("documentation/") and name not in own:
                assert z3.read(name) == z2.read(name), name
        assert z3.read("documentation/index.html") != z2.read("documentation/index.html")
        text = z3.read(entry).decode()
        assert "binaries/" in text and "README.md" in text and "MIT OR Apache-2.0" in text
        infos = z3.infolist()
        assert {i.date_time for i in infos} == {(1980, 1, 1, 0, 0, 0)}
        assert {i.compress_type for i in infos} == {zipfile.ZIP_DEFLATED}
        xml = z3.read("modelDescription.xml").decode()
    # The shipped XML is the copy kept in git, but for the generation date.
    kept = ROOT / "modelDescription" / "generated" / ident / "modelDescription-fmi3.xml"
    date = re.search(r'generationDateAndTime="([^"]*)"', xml).group(1)
    fixed = 'generationDateAndTime="1980-01-01T00:00:00Z"'
    assert xml.replace(f'generationDateAndTime="{date}"', fixed, 1) == kept.read_text()


@pytest.mark.parametrize("ident", IDS)
def test_binary_exports_every_fmi3_function(ident):
    lib = ctypes.CDLL(str(SHIPPED[ident]))
    assert [f for f in FMI3_FUNCTIONS if not hasattr(lib, f)] == []


def test_fmi3_example_runs_as_its_fmi2_version():
    """Through fmpy's FMI 3.0 master, Co-Simulation: the same results as FMI 2.0's."""
    kw = {"stop_time": 1.0, "output_interval": 0.1, "output": ["x"]}
    res2 = simulate_fmu(str(PACKED["Dahlquist"][1]), **kw)
    res3 = simulate_fmu(str(PACKED3["Dahlquist"]), **kw)
    assert list(res3["time"]) == list(res2["time"])
    assert list(res3["x"]) == list(res2["x"])
