"""fmu-manipulation-toolbox 2.0 (`fmutool -input X.fmu -check`), an independent checker: it
validates modelDescription.xml against the FMI 2.0 XSD ("Generic Conformity Checks") and then
applies the rules the schema cannot express ("Semantic Checks": causality/variability/initial
combinations, start values, ModelStructure). Both FMUs and the container FMU must pass with no
error or warning; copies broken on purpose must not (so the parsing below can fail).

Its output is one message per line, "LEVEL    | text"; the exit code is 0 only without errors.
"""

import re
import shutil
import subprocess
import sys
import zipfile
from pathlib import Path

import pytest

LINE = re.compile(r"^(DEBUG|INFO|WARNING|ERROR|CRITICAL)\s*\|\s?(.*)$")
COMPLIANT = "This FMU seems to be compliant with FMI-2.0."
NO_SEMANTIC_ERROR = "No semantic error against the FMI-2 standard."


def fmutool():
    exe = Path(sys.executable).parent / "fmutool"
    if not exe.is_file():
        found = shutil.which("fmutool")
        if not found:
            pytest.fail("fmutool is not installed (fmu-manipulation-toolbox==2.0 in requirements.txt)", pytrace=False)
        exe = Path(found)
    return str(exe)


def check(fmu):
    """Run `fmutool -input fmu -check`; returns (exit code, [(level, text)], raw output)."""
    proc = subprocess.run([fmutool(), "-input", str(fmu), "-check"], capture_output=True, text=True, timeout=300)
    raw = proc.stdout + proc.stderr
    messages = []
    for line in raw.splitlines():
        m = LINE.match(line.rstrip())
        if m:
            messages.append((m.group(1), m.group(2).strip()))
        elif line.strip() and messages:  # a continuation of the previous message
            level, text = messages[-1]
            messages[-1] = (level, text + "\n" + line.strip())
    return proc.returncode, messages, raw


def problems(messages):
    return [(level, text) for level, text in messages if level in ("WARNING", "ERROR", "CRITICAL")]


@pytest.fixture(scope="module")
def container_fmu(bs, plant_fmu, controller_fmu, tmp_path_factory):
    path = tmp_path_factory.mktemp("fmutool") / f"{bs.SYSTEM_NAME}.fmu"
    assert bs.build_container_fmu(plant_fmu, controller_fmu, path) == []
    return path


@pytest.mark.parametrize("which", ["plant", "controller", "container"])
def test_fmutool_check_reports_no_problems(which, plant_fmu, controller_fmu, container_fmu):
    fmu = {"plant": plant_fmu, "controller": controller_fmu, "container": container_fmu}[which]
    code, messages, raw = check(fmu)
    assert messages, f"no fmutool messages parsed from:\n{raw}"
    assert problems(messages) == [], raw
    texts = [t for _, t in messages]
    assert COMPLIANT in texts, raw
    assert NO_SEMANTIC_ERROR in texts, raw
    assert code == 0, raw


# ---------------------------------------------------------------------------
# copies broken on purpose: the check must flag each
# ---------------------------------------------------------------------------


def truncate(xml):
    return xml[: len(xml) // 3]  # cut mid-document: not well-formed


def bad_causality(xml):
    # one variable (y_e) with a causality the FMI 2.0 schema does not know
    edited, n = re.subn(r'(<ScalarVariable name="y_e"[^>]*?)causality="output"', r'\1causality="outptu"', xml, count=1)
    assert n == 1, "y_e's ScalarVariable not found"
    return edited


def output_missing_from_model_structure(xml):
    # schema-valid, but an output no longer listed in <ModelStructure><Outputs> (FMI 2.0 2.2.8)
    m = re.search(r"<Outputs>\s*(<Unknown [^>]*/>)", xml)
    assert m, "no <Outputs> entry found"
    return xml[: m.start(1)] + xml[m.end(1):]


BREAKAGES = {
    "truncated": (truncate, "CRITICAL", "is not well-formed XML"),
    "bad_causality": (bad_causality, "ERROR", "This FMU does not validate with FMI standard."),
    "output_missing": (output_missing_from_model_structure, "ERROR", "is not listed in <Outputs>"),
}


def broken_copy(src, dst, edit):
    with zipfile.ZipFile(src) as zin, zipfile.ZipFile(dst, "w", compression=zipfile.ZIP_DEFLATED) as zout:
        for info in zin.infolist():
            data = zin.read(info.filename)
            if info.filename == "modelDescription.xml":
                data = edit(data.decode("utf-8")).encode("utf-8")
            zout.writestr(info, data)
    return dst


@pytest.mark.parametrize("breakage", sorted(BREAKAGES))
def test_fmutool_check_flags_a_broken_copy(breakage, plant_fmu, tmp_path):
    edit, level, expected = BREAKAGES[breakage]
    fmu = broken_copy(plant_fmu, tmp_path / "AuvDepthPlant.fmu", edit)
    code, messages, raw = check(fmu)
    assert code != 0, f"fmutool -check exited 0 on a {breakage} modelDescription.xml:\n{raw}"
    found = problems(messages)
    assert found, raw
    assert any(lv == level and expected in text for lv, text in found), raw
    assert NO_SEMANTIC_ERROR not in [t for _, t in messages] or COMPLIANT not in [t for _, t in messages]
