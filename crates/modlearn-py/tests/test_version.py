"""One version for the project: the Python package's is the CLI's
(`modlearn --version`), and `modlearn.__version__` is the installed
distribution's (maturin takes both from Cargo.toml)."""

import importlib.metadata

import modlearn


def test_the_package_and_the_cli_have_one_version(cli):
    installed = importlib.metadata.version("modlearn")
    assert modlearn.__version__ == installed
    assert cli("--version").strip() == f"modlearn {installed}"
