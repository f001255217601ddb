"""Fixtures of the nac Python tests: the WAM model and the Rust reference
numbers (from `cargo run -p nac-multibody --example reference_values`)."""

import json
import os
import pathlib
import subprocess

import pytest

import nac

ROOT = pathlib.Path(__file__).resolve().parents[3]
WAM = ROOT / "assets" / "robots" / "wam7.urdf"


@pytest.fixture(scope="session")
def wam_path() -> pathlib.Path:
    return WAM


@pytest.fixture()
def wam() -> nac.Model:
    return nac.Model.from_urdf(WAM)


@pytest.fixture(scope="session")
def reference() -> dict:
    """The Rust crates' own numbers for the WAM at three states.

    `.ci/run` writes them once to the file named by NAC_REFERENCE_JSON;
    otherwise the example is run here through cargo."""
    path = os.environ.get("NAC_REFERENCE_JSON")
    if path:
        text = pathlib.Path(path).read_text()
    else:
        text = subprocess.run(
            ["cargo", "run", "--quiet", "--locked", "-p", "nac-multibody", "--example", "reference_values", str(WAM)],
            cwd=ROOT,
            check=True,
            capture_output=True,
            text=True,
        ).stdout
    data = json.loads(text)
    assert len(data["states"]) == 3
    return data
