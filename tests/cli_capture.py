"""The command line run in this process, its output captured: the helper of the command-line tests."""
import contextlib
import io

from ridgedyn.cli import main


def run_cli(argv):
    """``(exit status, stdout, stderr)`` of ``ridgedyn`` on ``argv``; argparse's own exit (a bad option or
    choice, status 2) is returned as a status."""
    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        try:
            rc = main(argv)
        except SystemExit as exc:
            rc = exc.code
    return rc, out.getvalue(), err.getvalue()
