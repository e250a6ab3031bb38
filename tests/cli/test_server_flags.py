"""The server's flags (issue 15, part 4): ``workbench serve`` and ``python launch.py`` refuse
a port outside 1-65535, a host they cannot bind and a negative or non-finite ``--seconds``
in one line with exit status 2, promptly; ``--host ''`` means 127.0.0.1."""

from __future__ import annotations

import subprocess
import sys
import time
from pathlib import Path

import pytest

from workbench.cli import main as cli
from workbench.core.errors import ModelError
from workbench.gui.binding import DEFAULT_HOST, check_host, check_port

REPO = Path(__file__).resolve().parents[2]
ELSEWHERE = "192.0.2.1"
"""An address of no machine here (TEST-NET-1, RFC 5737): a socket cannot bind to it."""


@pytest.mark.parametrize("port", [1, 8080, 65535])
def test_ports_in_range(port):
    assert check_port(port) == port


@pytest.mark.parametrize("port", [0, -1, 65536, 99999, 8080.5, True, "8080", float("nan")])
def test_ports_out_of_range(port):
    with pytest.raises(ModelError) as error:
        check_port(port)
    assert error.value.field == "--port"


@pytest.mark.parametrize("host", ["127.0.0.1", "localhost", "0.0.0.0"])
def test_hosts_of_this_machine(host):
    assert check_host(host) == host


def test_empty_host_means_this_machine_only():
    """``--host ''`` would bind every interface; it means 127.0.0.1, like no --host."""
    assert check_host("") == DEFAULT_HOST == "127.0.0.1"
    args = cli.build_parser().parse_args(["serve", "--host", ""])
    assert args.host == "127.0.0.1"


@pytest.mark.parametrize("host, words", [
    ("999.1.1.1", "resolve"), ("not a host", "resolve"), (ELSEWHERE, "not an address of"),
    (None, "host name"),
])
def test_hosts_that_cannot_be_bound_are_refused_quickly(host, words):
    start = time.monotonic()
    with pytest.raises(ModelError, match=words):
        check_host(host)
    assert time.monotonic() - start < 5.0


@pytest.mark.parametrize("argv, flag", [
    (["--port", "99999"], "--port"), (["--port", "-1"], "--port"), (["--port", "x"], "--port"),
    (["--host", "999.1.1.1"], "--host"), (["--host", "not a host"], "--host"),
    (["--host", ELSEWHERE], "--host"), (["--seconds", "-1"], "--seconds"),
    (["--seconds", "nan"], "--seconds"), (["--seconds", "inf"], "--seconds"),
    (["--max-sessions", "0"], "--max-sessions"), (["--max-sessions", "2.5"], "--max-sessions"),
    (["--max-sessions", "x"], "--max-sessions"),
])
def test_serve_refuses_bad_flags_before_starting(capsys, argv, flag):
    assert cli.main(["serve", *argv]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and f"argument {flag}:" in err
    assert "Traceback" not in err


@pytest.mark.parametrize("argv", [["--port", "99999"], ["--host", ELSEWHERE]])
def test_launch_py_exits_promptly(argv):
    """``python launch.py`` with a bad flag exits non-zero with one line, instead of hanging
    in viser's thread (the time limit covers the imports on a busy machine)."""
    result = subprocess.run([sys.executable, "launch.py", *argv], cwd=REPO, capture_output=True,
                            text=True, timeout=120)
    assert result.returncode == 2
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1 and argv[0] in lines[0] and "Traceback" not in result.stderr
