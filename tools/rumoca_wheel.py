"""Fetch, patch and build the rumoca Modelica compiler wheel with FMI export.

rumoca's published wheels refuse FMI targets ("FMI targets require the `fmi`
feature"), so the pinned sdist is built with the cargo feature ``rumoca/fmi``.
The sdist's root Cargo.toml carries a ``[patch.crates-io]`` table that points
at a vendored folder the sdist does not ship; it is dropped so that the crate
comes from crates.io.  (The unpatched diffsol only affects rumoca's own BDF
``simulate``; code generation is unaffected.)

The sdist is fetched from the package index pip is configured with (pip's own
setting, never a host written here) and checked against a pinned sha256.  The
built wheel is cached outside the clone, keyed by version and features, and
reused when present.

Usage: ``python tools/rumoca_wheel.py``  prints the path of the cached wheel,
building it first when absent.
"""
from __future__ import annotations

import hashlib
import json
import os
import re
import shutil
import subprocess
import sys
import tarfile
import tempfile
import time
import urllib.request
from pathlib import Path

VERSION = "0.10.2"
SDIST = f"rumoca-{VERSION}.tar.gz"
SDIST_SHA256 = "54e0c1b9527df87f6542f1b4755732792bd59394cc5217c12a540d83ca538205"
FEATURES = "rumoca/fmi"
CACHE = Path(os.environ.get("RUMOCA_WHEEL_CACHE",
                            Path.home() / ".cache" / "cstr-toolchain")) / f"rumoca-{VERSION}-{FEATURES.replace('/', '_')}"


def index_url() -> str:
    """The simple index that pip is configured with (pip's default when unset)."""
    out = subprocess.run([sys.executable, "-m", "pip", "config", "get", "global.index-url"],
                         capture_output=True, text=True)
    url = os.environ.get("PIP_INDEX_URL") or (out.stdout.strip() if out.returncode == 0 else "")
    if not url:
        from pip._internal.models.index import PyPI
        url = PyPI.simple_url
    return url.rstrip("/")


def fetch_sdist(dest: Path) -> Path:
    """Download the pinned sdist via the index's JSON simple API and verify its sha256."""
    req = urllib.request.Request(f"{index_url()}/rumoca/",
                                 headers={"Accept": "application/vnd.pypi.simple.v1+json"})
    with urllib.request.urlopen(req, timeout=120) as resp:
        files = json.load(resp)["files"]
    entry = next((f for f in files if f["filename"] == SDIST), None)
    if entry is None:
        raise SystemExit(f"rumoca_wheel: the index has no {SDIST}")
    with urllib.request.urlopen(entry["url"], timeout=600) as resp:
        data = resp.read()
    digest = hashlib.sha256(data).hexdigest()
    if digest != SDIST_SHA256:
        raise SystemExit(f"rumoca_wheel: {SDIST} sha256 {digest} != pinned {SDIST_SHA256}")
    path = dest / SDIST
    path.write_bytes(data)
    return path


def drop_patch_table(cargo_toml: Path) -> None:
    """Remove the ``[patch.crates-io]`` table (it names a folder absent from the sdist)."""
    text = cargo_toml.read_text()
    new = re.sub(r"^\[patch\.crates-io\]\n(?:(?!\[).*\n?)*", "", text, flags=re.M)
    if new == text:
        raise SystemExit(f"rumoca_wheel: no [patch.crates-io] table in {cargo_toml}")
    cargo_toml.write_text(new)


def build() -> Path:
    start = time.monotonic()
    CACHE.mkdir(parents=True, exist_ok=True)
    with tempfile.TemporaryDirectory(prefix="rumoca-build-") as tmp:
        tmp = Path(tmp)
        sdist = fetch_sdist(tmp)
        with tarfile.open(sdist) as tar:
            tar.extractall(tmp, filter="data")
        src = tmp / f"rumoca-{VERSION}"
        drop_patch_table(src / "Cargo.toml")
        out = tmp / "wheel"
        env = dict(os.environ, MATURIN_PEP517_ARGS=f"--features {FEATURES}")
        print(f"rumoca_wheel: building rumoca {VERSION} with --features {FEATURES} "
              "(about 30-35 min on 2 cores)", file=sys.stderr, flush=True)
        # pip's progress goes to stderr: stdout carries only the wheel's path (see main)
        subprocess.run([sys.executable, "-m", "pip", "wheel", "--no-deps", "-w", str(out), str(src)],
                       env=env, check=True, stdout=sys.stderr)
        wheels = list(out.glob("rumoca-*.whl"))
        if len(wheels) != 1:
            raise SystemExit(f"rumoca_wheel: expected one wheel, got {wheels}")
        target = CACHE / wheels[0].name
        shutil.move(str(wheels[0]), target)
    print(f"rumoca_wheel: built in {time.monotonic() - start:.0f} s", file=sys.stderr)
    return target


def cached() -> Path | None:
    wheels = sorted(CACHE.glob(f"rumoca-{VERSION}-*.whl"))
    return wheels[0] if wheels else None


def main() -> None:
    """Print the cached wheel's path (and nothing else) on stdout, building it when absent."""
    wheel = cached() or build()
    print(wheel)


if __name__ == "__main__":
    main()
