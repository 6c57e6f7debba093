"""Each FMU's documentation in its own FMI version: the FMI 3.0 archives'
index.html and model.md name FMI 3.0's functions and its Terminated state,
the FMI 2.0 ones FMI 2.0's, each with its version in the footer."""

import re
import zipfile

import pytest

from conftest import PACKED, PACKED3

DOCS = ["documentation/index.html", "documentation/model.md"]


def docs(path):
    with zipfile.ZipFile(path) as z:
        return {n: z.read(n).decode() for n in DOCS}


@pytest.mark.parametrize("ident", sorted(PACKED))
def test_fmi3_pages_name_no_fmi2_function_and_fmi2_pages_no_fmi3_one(ident):
    v2, v3 = docs(PACKED[ident][1]), docs(PACKED3[ident])
    for name, text in v3.items():
        assert not re.findall(r"\bfmi2[A-Z]\w*", text), (name, re.findall(r"\bfmi2[A-Z]\w*", text))
        assert "<!-- fmi" not in text, name
    for name, text in v2.items():
        assert not re.findall(r"\bfmi3[A-Z]\w*", text), (name, re.findall(r"\bfmi3[A-Z]\w*", text))
        assert "<!-- fmi" not in text, name
    assert "FMI 3.0 FMU <code>" in v3["documentation/index.html"]
    assert "FMI 2.0 FMU <code>" in v2["documentation/index.html"]
    assert "FMI 2.0 FMU" not in v3["documentation/index.html"]


@pytest.mark.parametrize("ident", sorted(PACKED))
def test_an_fmi3_error_leaves_terminated_not_the_error_state(ident):
    v2 = docs(PACKED[ident][1])["documentation/index.html"]
    v3 = docs(PACKED3[ident])["documentation/index.html"]
    assert "Error state" in v2 and "Terminated" not in v2
    assert "Terminated" in v3 and "the Error state" not in v3
    # The FMI 3.0 page names the calls that exist in FMI 3.0.
    assert "fmi3DoStep" in v3 or "fmi3Error" in v3
