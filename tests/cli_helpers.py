"""Running ``cmtool`` in-process from tests, and checking its one-line errors."""

from cmtool.cli import main


def run(capsys, *argv):
    """Run ``cmtool *argv``; return (exit code, stdout, stderr)."""
    code = main(list(argv))
    out, err = capsys.readouterr()
    return code, out, err


def assert_one_line_error(code, err, match):
    """Exit code 2, one line on stderr, no traceback, and ``match`` in it (any case)."""
    assert code == 2
    lines = err.strip().splitlines()
    assert len(lines) == 1 and "Traceback" not in err, err
    assert match.lower() in lines[0].lower(), lines[0]
