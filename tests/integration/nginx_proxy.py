"""nginx, from the machine's Debian package, run by a test in front of local app processes.

The configuration is ``deploy/nginx.conf`` itself, the file docker-compose mounts, with only
what ties it to docker-compose substituted: the upstream ``server app:8000 resolve …`` line
becomes one ``server 127.0.0.1:PORT …`` line per app process (its parameters kept; Debian's
nginx 1.22 has no ``resolve``, which needs 1.27.3), ``listen 80`` becomes a free loopback
port, and the pid file, logs and temporary files go to a directory of the test's own.  Every
other directive — ``proxy_next_upstream``, the headers, the keep-alive pool, the timeouts —
is the shipped one, so a test through this proxy fails when one of them is broken.

nginx runs unprivileged: as the invoking user, or as ``nobody`` when the tests run as root.
The access log records, per request, each upstream tried and its status, so a test can
count what every app process served and see nginx pass a request on to the next one.
"""

from __future__ import annotations

import os
import pwd
import re
import shutil
import signal
import subprocess
import tempfile
import time
from dataclasses import dataclass
from pathlib import Path
from types import TracebackType

import httpx
import pytest

from trustscout.sim.server import free_port

ROOT = Path(__file__).resolve().parents[2]
SHIPPED = ROOT / "deploy" / "nginx.conf"
UPSTREAM = re.compile(r"^([ \t]*)server[ \t]+app:8000[ \t]+resolve\b([^;\n]*);", re.M)
LISTEN = re.compile(r"^([ \t]*)listen[ \t]+80;", re.M)
HTTP = re.compile(r"^http[ \t]*\{", re.M)
#: method, path, final status, the upstreams tried ("a:1, b:2") and their statuses ("502, 200")
LOG_FORMAT = "'$request_method $request_uri $status \"$upstream_addr\" \"$upstream_status\"'"
LINE = re.compile(r'^(\S+) (\S+) (\d+) "([^"]*)" "([^"]*)"$')


def nginx_binary() -> str:
    """The nginx executable; without one the scale-out test fails (a skipped test checks nothing)."""
    found = shutil.which("nginx") or next(
        (p for p in ("/usr/sbin/nginx", "/usr/local/sbin/nginx") if os.access(p, os.X_OK)), None)
    if found:
        return found
    pytest.fail("nginx is not installed, and the scale-out test needs it: apt-get install -y nginx "
                "(.ci/run installs the Debian package)")


def _one(pattern: re.Pattern[str], repl: str, text: str, what: str) -> str:
    out, n = pattern.subn(repl, text)
    assert n == 1, f"deploy/nginx.conf: expected exactly one {what} to substitute, found {n}"
    return out


def render(shipped: str, upstream_ports: list[int], listen_port: int, prefix: Path) -> str:
    """``deploy/nginx.conf`` pointed at local app processes, listening on ``listen_port``."""
    text = _one(UPSTREAM, lambda m: "\n".join(  # type: ignore[arg-type]
        f"{m[1]}server 127.0.0.1:{p}{m[2]};" for p in upstream_ports), shipped,
        "'server app:8000 resolve …;' line")
    text = _one(LISTEN, rf"\g<1>listen 127.0.0.1:{listen_port};", text, "'listen 80;'")
    paths = "".join(f"\n    {kind}_temp_path {prefix / kind};"
                    for kind in ("client_body", "proxy", "fastcgi", "uwsgi", "scgi"))
    text = _one(HTTP, "http {\n    log_format upstreams " + LOG_FORMAT + ";\n"
                f"    access_log {prefix / 'access.log'} upstreams;{paths}", text, "'http {' block")
    return f"pid {prefix / 'nginx.pid'};\nerror_log {prefix / 'error.log'} warn;\n{text}"


@dataclass(frozen=True)
class Logged:
    method: str
    path: str
    status: int
    upstreams: list[str]  # every upstream tried, in order ("127.0.0.1:PORT")
    statuses: list[str]  # their answers ("502", "200", or "-" for a connection that failed)


class Nginx:
    """``with Nginx([port_a, port_b], tmp) as proxy: proxy.url``; stopped at exit."""

    def __init__(self, upstream_ports: list[int], log_dir: Path) -> None:
        self.binary = nginx_binary()
        self.port = free_port()
        self.log_dir = log_dir
        self.prefix = Path(tempfile.mkdtemp(prefix="ts-nginx-"))  # readable by an unprivileged nginx
        self.conf = self.prefix / "nginx.conf"
        self.conf.write_text(render(SHIPPED.read_text(), upstream_ports, self.port, self.prefix))
        self.user: int | None = None
        self.group: int | None = None
        if os.geteuid() == 0:  # tests as root: nginx as nobody, owning only its own directory
            nobody = pwd.getpwnam("nobody")
            self.user, self.group = nobody.pw_uid, nobody.pw_gid
            os.chown(self.prefix, self.user, self.group)
            os.chown(self.conf, self.user, self.group)
        self.proc: subprocess.Popen[bytes] | None = None

    @property
    def url(self) -> str:
        return f"http://127.0.0.1:{self.port}"

    def _run(self, *args: str, **kwargs: object) -> subprocess.Popen[bytes]:
        who = {} if self.user is None else {"user": self.user, "group": self.group, "extra_groups": []}
        cmd = [self.binary, "-p", str(self.prefix), "-c", str(self.conf), "-e", str(self.prefix / "error.log"), *args]
        kwargs.setdefault("stdout", subprocess.PIPE)
        return subprocess.Popen(cmd, stderr=subprocess.STDOUT, **who, **kwargs)  # type: ignore[call-overload,no-any-return]

    def start(self) -> Nginx:
        check = self._run("-t")
        out = check.communicate(timeout=30)[0].decode(errors="replace")
        assert check.returncode == 0, f"nginx rejects the rendered deploy/nginx.conf:\n{out}"
        with (self.log_dir / "nginx-stdout.log").open("ab") as out:  # never a pipe nobody reads
            self.proc = self._run("-g", "daemon off;", start_new_session=True, stdout=out)
        try:
            self._wait_healthy()
        except BaseException:  # stopped here: __exit__ does not run when __enter__ fails
            self.stop()
            raise
        return self

    def _wait_healthy(self) -> None:
        assert self.proc is not None
        deadline = time.monotonic() + 30
        while time.monotonic() < deadline:
            if self.proc.poll() is not None:
                said = (self.log_dir / "nginx-stdout.log").read_text(errors="replace") + self.errors()
                raise AssertionError(f"nginx exited at start: {said}")
            try:
                if httpx.get(f"{self.url}/api/v1/health", timeout=2).status_code == 200:
                    return
            except httpx.TransportError:
                pass
            time.sleep(0.1)
        raise AssertionError(f"nginx did not answer on {self.url} within 30 s")

    def log(self) -> list[Logged]:
        out = []
        for line in (self.prefix / "access.log").read_text().splitlines():
            m = LINE.match(line)
            assert m, f"unexpected access log line: {line!r}"
            method, path, status, ups, sts = m.groups()
            out.append(Logged(method, path, int(status), ups.split(", "), sts.split(", ")))
        return out

    def errors(self) -> str:
        path = self.prefix / "error.log"
        return path.read_text() if path.exists() else ""

    def stop(self) -> None:
        if self.proc is not None and self.proc.poll() is None:
            os.killpg(self.proc.pid, signal.SIGQUIT)  # graceful: workers finish, then exit
            try:
                self.proc.wait(15)
            except subprocess.TimeoutExpired:
                os.killpg(self.proc.pid, signal.SIGKILL)
                self.proc.wait(10)
        self.proc = None
        for name in ("access.log", "error.log", "nginx.conf"):  # kept beside the test's logs
            if (self.prefix / name).exists():
                shutil.copy(self.prefix / name, self.log_dir / f"nginx-{name}")
        shutil.rmtree(self.prefix, ignore_errors=True)

    def __enter__(self) -> Nginx:
        return self.start()

    def __exit__(self, et: type[BaseException] | None, ev: BaseException | None,
                 tb: TracebackType | None) -> None:
        self.stop()
