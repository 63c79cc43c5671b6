"""The package as a user first meets it: its version and its licence files (issue 16)."""

import os
import subprocess
import sys

import pytest

import pneu


def test_version_and_licence_files():
    r = subprocess.run([sys.executable, "-m", "pneu.cli", "--version"], capture_output=True, text=True, check=False)
    assert r.returncode == 0 and r.stdout.strip() == f"pneu {pneu.__version__}"
    root = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
    for name, words in [("LICENSE-MIT", "Permission is hereby granted"), ("LICENSE-APACHE", "Apache License")]:
        with open(os.path.join(root, name)) as f:
            assert words in f.read()


@pytest.mark.parametrize("module, call, extra", [
    ("pandas", lambda: pneu.simulate("abry16_test2").to_pandas(), "pandas"),
    ("control", lambda: pneu.regulation_tf(125.0, 5e5), "control"),
    ("scipy", lambda: pneu.identify(pneu.simulate("abry16_test2"), "abry16_realistic", "friction"), "identify"),
    ("matplotlib", lambda: pneu.simulate("abry16_test2").plot(), "plot"),
])
def test_a_missing_optional_dependency_names_the_extra(monkeypatch, module, call, extra):
    # a module set to None in sys.modules fails to import, as an absent one does
    for name in [m for m in sys.modules if m == module or m.startswith(module + ".")]:
        monkeypatch.delitem(sys.modules, name)
    monkeypatch.setitem(sys.modules, module, None)
    with pytest.raises(ImportError, match=rf"pip install 'pneu\[{extra}\]'"):
        call()
