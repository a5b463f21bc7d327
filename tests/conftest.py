"""Shared test fixtures."""
import pytest

from ujfe.cli import main


@pytest.fixture
def cli(capsys):
    """Run ``python -m ujfe`` in-process: ``cli(*argv)`` -> (exit code, stdout, stderr)."""
    def run(*argv):
        code = main(list(argv))
        out, err = capsys.readouterr()
        return code, out, err
    return run
