"""The command line run in-process: its exit code and what it printed."""
from roverbench.bench.cli.main import main


def run_cli(capsys, *argv):
    """(exit code, stdout, stderr) of `roverbench ARGV`."""
    code = main([str(arg) for arg in argv])
    out, err = capsys.readouterr()
    return code, out, err
