"""The packed FMU binaries load on older Linux distributions: no glibc symbol newer than 2.17
(RHEL/Rocky 7 and 8, Ubuntu 18.04/20.04, Debian 9-11). packaging builds them with
`cargo zigbuild --target x86_64-unknown-linux-gnu.2.17`; a plain host build needs GLIBC_2.34 here."""

import os
import re
import subprocess
import zipfile

import pytest

from conftest import FMU_DIR

FMUS = ["AuvDepthPlant", "NnDepthController", "AuvSensors"]
MAX_GLIBC = (2, 17)


def glibc_versions(path):
    """The GLIBC_x.y symbol versions a shared library needs, from its dynamic symbol table."""
    out = subprocess.run(["objdump", "-T", str(path)], check=True, capture_output=True, text=True).stdout
    return {tuple(int(p) for p in v.split(".")) for v in re.findall(r"GLIBC_(\d+(?:\.\d+)+)", out)}


@pytest.mark.parametrize("model", FMUS)
def test_binary_needs_no_glibc_newer_than_2_17(model, tmp_path):
    with zipfile.ZipFile(FMU_DIR / f"{model}.fmu") as z:
        lib = tmp_path / f"{model}.so"
        lib.write_bytes(z.read(f"binaries/linux64/{model}.so"))
    versions = glibc_versions(lib)
    assert versions, f"{model}.so lists no GLIBC symbol versions: objdump output not understood"
    newest = max(versions)
    assert newest <= MAX_GLIBC, (
        f"{model}.so needs GLIBC_{'.'.join(map(str, newest))} (at most 2.17 wanted): packaging fell back to a "
        "host build? (cargo-zigbuild and ziglang come from requirements.txt)"
    )


HOST_LIBC = "/lib/x86_64-linux-gnu/libc.so.6"


@pytest.mark.skipif(not os.path.exists(HOST_LIBC), reason=f"{HOST_LIBC} is not there (not Debian x86-64)")
def test_glibc_versions_reads_the_host_libc():
    # The parser itself: Debian 12's libc defines versions from 2.2.5 to 2.36.
    versions = glibc_versions(HOST_LIBC)
    assert (2, 2, 5) in versions and (2, 34) in versions and max(versions) > MAX_GLIBC
