"""Running escooter-stability in-process, shared by the subcommand tests."""

import json
import signal

from escooter_stability.cli import main


def run(capsys, *argv):
    """Run the command line; return (exit code, stdout, stderr)."""
    code = main(list(argv))
    out, err = capsys.readouterr()
    return code, out, err


def run_json(capsys, *argv):
    """Run the command line, check it succeeded and parse its JSON output."""
    code, out, err = run(capsys, *argv)
    assert code == 0, err
    return json.loads(out)


def default_sigint():
    """
    Give a child process the default SIGINT (a preexec_fn for subprocess.Popen).

    A shell starts background jobs with SIGINT ignored and children inherit that, so
    Python would not turn Ctrl-C into KeyboardInterrupt in the child.
    """
    signal.signal(signal.SIGINT, signal.SIG_DFL)
