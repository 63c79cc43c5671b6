"""The package as a user first meets it: its version and its licence files (issue 16)."""

import os
import subprocess
import sys

import pneu


def test_version_and_licence_files():
    r = subprocess.run([sys.executable, "-m", "pneu.cli", "--version"], capture_output=True, text=True, check=False)
    assert r.returncode == 0 and r.stdout.strip() == f"pneu {pneu.__version__}"
    root = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
    for name, words in [("LICENSE-MIT", "Permission is hereby granted"), ("LICENSE-APACHE", "Apache License")]:
        with open(os.path.join(root, name)) as f:
            assert words in f.read()
