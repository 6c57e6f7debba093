"""The declared oldest Rust (Cargo.toml's workspace rust-version) holds
where cargo metadata can tell: every workspace member inherits it, the
resolver is the Rust-version-aware one, and no locked crate declares a
newer rust-version. (The workspace's own code is built and tested with
that very compiler, Debian 13's rustc 1.85.1, by scripts/msrv.sh in test.sh.)"""

import json
import subprocess
import tomllib

from conftest import ROOT


def version(text):
    return tuple(int(p) for p in text.split("."))[:2]


def metadata():
    # Not --offline: metadata reads the manifests of every locked crate, also
    # those of other platforms that no build here downloads (a fresh machine
    # has none of them yet); --locked keeps it to the lockfile.
    out = subprocess.run(["cargo", "metadata", "--format-version", "1", "--locked"],
                         cwd=ROOT, capture_output=True, text=True, timeout=300)
    assert out.returncode == 0, out.stderr
    return json.loads(out.stdout)


def test_members_inherit_the_declared_rust_version_and_no_locked_crate_needs_more():
    manifest = tomllib.loads((ROOT / "Cargo.toml").read_text())
    declared = manifest["workspace"]["package"]["rust-version"]
    assert manifest["workspace"]["resolver"] == "3"
    m = metadata()
    members = set(m["workspace_members"])
    packages = {p["id"]: p for p in m["packages"]}
    assert members
    for pid in members:
        p = packages[pid]
        assert p.get("rust_version") == declared, f"{p['name']}: rust-version.workspace = true"
    newer = [f"{p['name']} {p['version']} needs Rust {p['rust_version']}"
             for pid, p in packages.items()
             if pid not in members and p.get("rust_version")
             and version(p["rust_version"]) > version(declared)]
    assert not newer, f"above the declared Rust {declared}: {newer}"
