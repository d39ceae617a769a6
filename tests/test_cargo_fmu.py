"""`cargo fmu` as a new user meets it: installed with `cargo install --path cargo-fmu`, run on crates
outside the workspace (a temporary directory, a path dependency on fmi-export, no describe program).

* The quickstart cannot rot: the code blocks of README.md's "Export your own model" (Cargo.toml,
  src/lib.rs, the commands, the fmpy snippet) are built and run as written (the one substitution:
  `/path/to/this/repo`), both FMUs validated by fmpy and simulated, co-simulation against the
  closed form of forward Euler (x(10) = 0.9^100) and Model Exchange under CVode against exp(-10).
* The ported Dahlquist (examples/dahlquist/src/lib.rs, copied out with a cdylib-only Cargo.toml)
  becomes FMI 2.0 and 3.0 FMUs with `cargo fmu build --fmi both`: validated, x(10) = 0.9^100.
* Broken variable tables (the quickstart's with one row edited) stop `cargo fmu build` with a
  nonzero exit code and a message naming the row.

CI cost: cargo-fmu is installed with a target directory under target/ and every outside crate
builds into one shared target directory (the crates' `target` is a link to it), so repeated runs
compile only the small crates. The outside crates are host builds (FMU_HOST_BUILD=1): the
workspace's FMUs, packed through the same code by `packaging`, cover the cargo-zigbuild path
(tests/test_binaries.py checks their glibc).
"""

import math
import os
import re
import shutil
import subprocess
from pathlib import Path

import pytest
from fmpy import simulate_fmu
from fmpy.validation import validate_fmu

from conftest import REPO_ROOT

README = REPO_ROOT / "README.md"
PLACEHOLDER = "/path/to/this/repo"
# Kept between runs (incremental): the installed cargo-fmu and the outside crates' build output.
CACHE = REPO_ROOT / "target" / "outside-crates"
EULER_X10 = 0.9**100


def readme_blocks():
    """The fenced code blocks of the section "Export your own model": [(language, text)]."""
    text = README.read_text()
    section = text.split("\n## Export your own model\n", 1)[1].split("\n## ", 1)[0]
    return re.findall(r"^```(\w+)\n(.*?)^```", section, flags=re.S | re.M)


def block(language):
    found = [t for lang, t in readme_blocks() if lang == language]
    assert len(found) == 1, f"README 'Export your own model': expected one {language} block, found {len(found)}"
    return found[0]


def run(cmd, cwd, env=None, check=True):
    r = subprocess.run(cmd, cwd=cwd, env=env, capture_output=True, text=True)
    if check and r.returncode != 0:
        pytest.fail(f"{' '.join(map(str, cmd))} failed ({r.returncode}):\n{r.stdout}\n{r.stderr}", pytrace=False)
    return r


@pytest.fixture(scope="module")
def cargo_env():
    """`cargo install --path <repo>/cargo-fmu` (the README's command, into target/outside-crates), and
    an environment whose PATH finds the installed cargo-fmu, so `cargo fmu` is the installed one."""
    commands = block("sh")
    assert f"cargo install --path {PLACEHOLDER}/cargo-fmu" in commands
    assert "cargo fmu build --fmi both" in commands
    root = CACHE / "cargo-root"
    run(
        ["cargo", "install", "--quiet", "--locked", "--force", "--path", str(REPO_ROOT / "cargo-fmu"),
         "--root", str(root), "--target-dir", str(CACHE / "install-target")],
        cwd=REPO_ROOT,
    )
    env = dict(os.environ)
    env["PATH"] = f"{root / 'bin'}{os.pathsep}{env.get('PATH', '')}"
    env["FMU_HOST_BUILD"] = "1"
    env.pop("CARGO_TARGET_DIR", None)  # the crates' own target (the shared link) is the README's
    return env


def outside_crate(tmp_path, name, cargo_toml, lib_rs):
    """A crate in a temporary directory outside the workspace whose `target` is the shared one."""
    crate = tmp_path / name
    (crate / "src").mkdir(parents=True)
    (crate / "Cargo.toml").write_text(cargo_toml.replace(PLACEHOLDER, str(REPO_ROOT)))
    (crate / "src" / "lib.rs").write_text(lib_rs)
    # The workspace's lock file: the same dependency versions as the workspace (so the shared target
    # is reused), and no registry index update per crate (cargo drops the entries it does not need).
    shutil.copy(REPO_ROOT / "Cargo.lock", crate / "Cargo.lock")
    shared = CACHE / "target"
    shared.mkdir(parents=True, exist_ok=True)
    (crate / "target").symlink_to(shared, target_is_directory=True)
    assert REPO_ROOT not in crate.resolve().parents, "the crate must be outside the workspace"
    return crate


def fresh_fmus(crate, model):
    paths = [crate / "target" / "fmu" / f"{model}.fmu", crate / "target" / "fmu" / "fmi3" / f"{model}.fmu"]
    for p in paths:
        p.unlink(missing_ok=True)
    return paths


def cargo_fmu_build(crate, env, *extra, check=True):
    return run(["cargo", "fmu", "build", *extra], cwd=crate, env=env, check=check)


def test_the_readme_quickstart_builds_validates_and_simulates(tmp_path, cargo_env):
    crate = outside_crate(tmp_path, "decay", block("toml"), block("rust"))
    fmus = fresh_fmus(crate, "Decay")
    r = cargo_fmu_build(crate, cargo_env, "--fmi", "both")
    assert r.stdout.count("wrote ") == 2, r.stdout
    for p in fmus:
        assert p.is_file(), f"{p} not written:\n{r.stdout}"
    # The README's fmpy snippet, run as written from the crate's folder.
    cwd = os.getcwd()
    os.chdir(crate)
    try:
        exec(compile(block("python"), "README.md (Export your own model)", "exec"), {})
    finally:
        os.chdir(cwd)
    for p in fmus:
        assert validate_fmu(str(p)) == [], p
        cs = simulate_fmu(str(p), output_interval=0.1)
        assert cs["time"][-1] == pytest.approx(10.0)
        assert cs["x"][-1] == pytest.approx(EULER_X10, rel=1e-12), p
        me = simulate_fmu(str(p), fmi_type="ModelExchange", relative_tolerance=1e-10, output_interval=0.1)
        # CVode's absolute tolerance bounds the error, not a relative one (x falls to 4.5e-5).
        assert max(abs(x - math.exp(-t)) for t, x in zip(me["time"], me["x"])) < 1e-7, p


def test_the_ported_dahlquist_outside_the_workspace_becomes_both_fmus(tmp_path, cargo_env):
    cargo_toml = f"""[package]
name = "dahlquist-outside"
version = "0.1.0"
edition = "2021"

[lib]
crate-type = ["cdylib"]

[dependencies]
fmi-export = {{ path = "{PLACEHOLDER}/fmi-export" }}

[workspace]
"""
    lib_rs = (REPO_ROOT / "examples" / "dahlquist" / "src" / "lib.rs").read_text()
    crate = outside_crate(tmp_path, "dahlquist-outside", cargo_toml, lib_rs)
    assert not (crate / "src" / "bin").exists()
    fmus = fresh_fmus(crate, "Dahlquist")
    cargo_fmu_build(crate, cargo_env, "--fmi", "both")
    for p in fmus:
        assert validate_fmu(str(p)) == [], p
        r = simulate_fmu(str(p), output_interval=0.1)
        assert r["x"][-1] == pytest.approx(EULER_X10, rel=1e-12), p


# (edit of the quickstart's lib.rs: old -> new, the message `cargo fmu build` must print)
BROKEN = {
    "duplicate name": (
        't.derivative("der(x)", 2,', 't.derivative("x", 2,',
        "Decay: invalid variable table: row 1 ('x'): duplicate name 'x' (also row 0)",
    ),
    "duplicate value reference": (
        't.parameter("k", 3,', 't.parameter("k", 1,',
        "Decay: invalid variable table: row 2 ('k'): duplicate value reference 1 ('k', also row 0 'x')",
    ),
    "dependency on an unknown variable": (
        '"x", &["x"]', '"x", &["y"]',
        "Decay: invalid variable table: row 1 ('der(x)'): 'der(x)' depends on 'y', which is not an input or a state",
    ),
    "start outside min/max": (
        "|m, v| m.k = v);", "|m, v| m.k = v).range(Some(0.0), Some(0.5));",
        "Decay: invalid variable table: row 2 ('k'): 'k': start value 1 is outside its range [0, 0.5]",
    ),
    "state without derivative": (
        't.derivative("der(x)", 2, "1/s", "der(x) = -k x", "x", &["x"], |m| -m.k * m.x).initially(&["x", "k"]);', "",
        "Decay: invalid variable table: row 0 ('x'): the continuous state 'x' has no derivative row",
    ),
}


@pytest.mark.parametrize("case", list(BROKEN))
def test_an_inconsistent_table_stops_the_build_naming_the_row(tmp_path, cargo_env, case):
    old, new, message = BROKEN[case]
    lib_rs = block("rust")
    assert old in lib_rs, f"the README's model changed: '{old}' not found"
    crate = outside_crate(tmp_path, "decay", block("toml"), lib_rs.replace(old, new, 1))
    fmus = fresh_fmus(crate, "Decay")
    r = cargo_fmu_build(crate, cargo_env, "--fmi", "both", check=False)
    assert r.returncode != 0, r.stdout + r.stderr
    assert f"cargo fmu: error: decay: {message}" in r.stderr, r.stderr
    assert not any(p.exists() for p in fmus), "no FMU from a broken table"


def test_a_crate_without_cdylib_is_refused_with_the_fix(tmp_path, cargo_env):
    crate = outside_crate(
        tmp_path, "decay", block("toml").replace('crate-type = ["cdylib"]', 'crate-type = ["rlib"]'), block("rust")
    )
    r = cargo_fmu_build(crate, cargo_env, check=False)
    assert r.returncode != 0
    assert "builds no cdylib: an FMU crate needs `[lib] crate-type = [\"cdylib\"]`" in r.stderr, r.stderr
