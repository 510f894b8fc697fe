"""The package builds a wheel that holds every sub-package, its licence and its version,
and ``linkage --version`` prints that version."""

from __future__ import annotations

import subprocess
import sys
import zipfile
from pathlib import Path

from click.testing import CliRunner

from linkage_cli.cli import main

ROOT = Path(__file__).resolve().parents[1]


def test_a_wheel_builds_with_every_sub_package_the_licence_and_the_version(tmp_path):
    done = subprocess.run([sys.executable, "-m", "pip", "wheel", str(ROOT), "--no-deps",
                           "-q", "-w", str(tmp_path)],
                          capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, done.stderr
    (wheel,) = tmp_path.glob("linkage_cli-*.whl")
    names = zipfile.ZipFile(wheel).namelist()
    packages = {n.split("/")[1] for n in names if n.startswith("linkage_cli/") and n.count("/") > 1}
    assert packages == {"geometry", "mechanism", "solving", "show", "sweep"}
    metadata = zipfile.ZipFile(wheel).read(
        next(n for n in names if n.endswith("METADATA"))).decode()
    version = wheel.name.split("-")[1]
    assert "License: MIT" in metadata and f"Version: {version}" in metadata
    assert any(n.endswith("LICENSE") for n in names)
    assert version in CliRunner().invoke(main, ["--version"]).output
