"""The reference result in each FMU's documentation/reference/: the packed
FMU, replayed on its own <id>_in.csv as the page says (tests/doc_reference.py),
matches its own <id>_ref.csv within the CompareRelTol of its <id>_ref.opt.
When a model changes on purpose, `.venv/bin/python scripts/doc-figures.py`
records the references and figures anew (commit them)."""

import zipfile

import numpy as np
import pytest

from conftest import PACKED
from doc_reference import COMPARE_REL_TOL, REFERENCES, read_csv, replay


def test_every_fmu_has_a_reference():
    assert set(REFERENCES) == set(PACKED)


@pytest.mark.parametrize("ident", sorted(REFERENCES))
def test_fmu_reproduces_its_reference(ident):
    ref = REFERENCES[ident]
    path = PACKED[ident][1]
    with zipfile.ZipFile(path) as z:
        base = f"documentation/reference/{ident}"
        in_csv = z.read(f"{base}_in.csv").decode() if ref["inputs"] else None
        head, expected = read_csv(z.read(f"{base}_ref.csv").decode())
        opt = dict(line.split(", ") for line in z.read(f"{base}_ref.opt").decode().splitlines())
    assert float(opt["StepSize"]) == ref["step"] and float(opt["StopTime"]) == ref["stop"]
    assert float(opt["CompareRelTol"]) == COMPARE_REL_TOL
    assert head == ["time", *ref["outputs"]]
    t, got = replay(path, ref, in_csv)
    assert t.size == expected.shape[0] == round(ref["stop"] / ref["step"]) + 1
    np.testing.assert_allclose(t, expected[:, 0], rtol=0, atol=1e-12)
    for j, name in enumerate(ref["outputs"], start=1):
        scale = np.max(np.abs(expected[:, j]))
        err = np.max(np.abs(got[name] - expected[:, j]))
        assert err <= COMPARE_REL_TOL * scale, (
            f"{ident}.{name}: max |x - x_ref| = {err:.3g} > {COMPARE_REL_TOL:g} * {scale:.3g}; "
            "if the model changed on purpose, run scripts/doc-figures.py and commit")


def test_reference_input_is_a_closed_loop_that_settles():
    """The controller's reference input is a real closed loop: y reaches
    y_ref = 0.2 m within 5 % and the command saturates at the start."""
    with zipfile.ZipFile(PACKED["IntegralSMC"][1]) as z:
        head, inputs = read_csv(z.read("documentation/reference/IntegralSMC_in.csv").decode())
        _, out = read_csv(z.read("documentation/reference/IntegralSMC_ref.csv").decode())
    y = inputs[:, head.index("y")]
    assert abs(y[-1] - 0.2) < 0.01 and y[0] == 0.0
    assert np.max(np.abs(out[:, 1])) == pytest.approx(0.02)
