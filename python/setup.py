"""Build of the nspfem Python package.

``pip install ./python`` (from the repository root) runs
``cargo build --release`` on the crate in the parent folder of this file
(or in ``$NSPFEM_CRATE_DIR``) and puts the shared library and the command
line into the package: ``nspfem/_lib/libnspfem.so`` and ``nspfem/_bin/nspfem``.
The artefacts' paths come from cargo's own messages, so ``CARGO_TARGET_DIR``
and cargo configuration are honoured. Set ``NSPFEM_CARGO_FLAGS`` for extra
flags (e.g. ``--features mgis``).
"""

import json
import os
import shlex
import shutil
import subprocess
import sys
from pathlib import Path

from setuptools import setup
from setuptools.command.build_py import build_py
from setuptools.dist import Distribution

HERE = Path(__file__).resolve().parent


def crate_dir() -> Path:
    root = Path(os.environ.get("NSPFEM_CRATE_DIR", HERE.parent)).resolve()
    if not (root / "Cargo.toml").is_file() or not (root / "include" / "nspfem.h").is_file():
        sys.exit(
            f"nspfem: {root} is not the nspfem repository (no Cargo.toml/include/nspfem.h); "
            "build from the repository with `pip install ./python`, or set NSPFEM_CRATE_DIR"
        )
    return root


def cargo_build(root: Path) -> tuple[Path, Path]:
    """Runs cargo; returns (libnspfem.so, nspfem executable)."""
    cargo = os.environ.get("CARGO", shutil.which("cargo") or str(Path.home() / ".cargo" / "bin" / "cargo"))
    cmd = [cargo, "build", "--release", "--message-format=json-render-diagnostics"]
    cmd += shlex.split(os.environ.get("NSPFEM_CARGO_FLAGS", ""))
    print("nspfem: " + " ".join(cmd) + f"  (in {root})", file=sys.stderr, flush=True)
    try:
        proc = subprocess.run(cmd, cwd=root, stdout=subprocess.PIPE, check=False)
    except FileNotFoundError:
        sys.exit("nspfem: cargo not found (install Rust from https://rustup.rs, or set CARGO)")
    if proc.returncode != 0:
        sys.exit(f"nspfem: cargo build --release failed (exit status {proc.returncode}); see the messages above")
    lib = exe = None
    for line in proc.stdout.decode("utf-8", "replace").splitlines():
        try:
            msg = json.loads(line)
        except ValueError:
            continue
        if msg.get("reason") != "compiler-artifact" or msg.get("target", {}).get("name") != "nspfem":
            continue
        kinds = msg["target"].get("kind", [])
        if "cdylib" in kinds:
            lib = next((Path(f) for f in msg.get("filenames", []) if f.endswith(".so")), lib)
        if "bin" in kinds and msg.get("executable"):
            exe = Path(msg["executable"])
    if lib is None or exe is None:
        sys.exit(f"nspfem: cargo did not report libnspfem.so and the nspfem executable (got {lib}, {exe})")
    return lib, exe


class BuildWithCargo(build_py):
    """build_py that also builds the Rust crate and copies its artefacts in."""

    def run(self) -> None:
        super().run()
        lib, exe = cargo_build(crate_dir())
        pkg = Path(self.build_lib) / "nspfem"
        for src, sub in ((lib, "_lib"), (exe, "_bin")):
            dest = pkg / sub / src.name
            dest.parent.mkdir(parents=True, exist_ok=True)
            shutil.copy2(src, dest)  # keeps the executable bit
            print(f"nspfem: {src} -> {dest}", file=sys.stderr)


class BinaryDistribution(Distribution):
    """The package carries a native library: platform-specific wheel."""

    def has_ext_modules(self) -> bool:
        return True


setup(cmdclass={"build_py": BuildWithCargo}, distclass=BinaryDistribution)
