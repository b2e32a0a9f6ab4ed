"""The `planarmp serve` command: the web app on a local port until Ctrl-C or SIGTERM."""
from __future__ import annotations

import os
import signal
import sys

from ..errors import PlanarmpError


def add_serve_command(sub) -> None:
    s = sub.add_parser("serve", help="scenes, plans and benchmark results in the browser (offline)")
    s.add_argument("--port", type=int, default=8765, help="TCP port (0: any free port); default 8765")
    s.add_argument("--host", default="127.0.0.1",
                   help="address to listen on; default 127.0.0.1 (this machine only)")
    s.add_argument("--bench", action="append", default=[], metavar="DIR",
                   help="a `planarmp bench` output directory (or a folder of them) to browse; repeatable")
    s.add_argument("--jobs", type=int, default=2, help="plans run at once (each in its own process); default 2")
    s.add_argument("--max-time", type=float, default=60.0, help="the longest time limit a plan may ask [s]")
    s.set_defaults(fn=cmd_serve)


def _loopback(host: str) -> bool:
    import ipaddress
    if host == "localhost":
        return True
    try:
        return ipaddress.ip_address(host).is_loopback
    except ValueError:
        return False


def _stopped(signum, frame) -> None:
    """A stop signal after uvicorn's graceful shutdown: nothing left to do."""


def _server(app, config):
    """uvicorn's server, which on SIGINT / SIGTERM kills the running jobs first: requests waiting
    on them are answered at once (503), so the graceful shutdown has nothing to wait for."""
    import uvicorn

    class Server(uvicorn.Server):
        def handle_exit(self, sig, frame):
            app.state.runner.shutdown()
            super().handle_exit(sig, frame)
    return Server(config)


def cmd_serve(args) -> int:
    import socket
    try:
        import uvicorn

        from .app import create_app
    except ImportError as exc:
        raise PlanarmpError(f"planarmp serve needs the web extra ({exc.name} is missing): "
                            f"pip install 'planarmp[web]'") from None
    if not 0 <= args.port <= 65535:
        raise PlanarmpError(f"--port must be in [0, 65535], got {args.port}")
    if not 1 <= args.jobs <= 64:
        raise PlanarmpError(f"--jobs must be in [1, 64], got {args.jobs}")
    if not 0 < args.max_time <= 3600:
        raise PlanarmpError(f"--max-time must be in (0, 3600] s, got {args.max_time}")
    for d in args.bench:
        if not os.path.isdir(d):
            raise PlanarmpError(f"--bench {d}: not a directory")
    family = socket.AF_INET6 if ":" in args.host else socket.AF_INET
    sock = socket.socket(family, socket.SOCK_STREAM)
    sock.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
    try:
        sock.bind((args.host, args.port))
        sock.listen(128)  # connections wait in the backlog until the server accepts them
    except OSError as exc:
        sock.close()
        raise PlanarmpError(f"cannot listen on {args.host}:{args.port}: {exc.strerror or exc}") from None
    port = sock.getsockname()[1]
    app = create_app(args.bench, max_jobs=args.jobs, max_time=args.max_time)
    sys.stderr.write("planarmp serve: loading planarmp, OMPL and the compiled kernels (the first start after an "
                     "install compiles them: up to a minute)\n")
    sys.stderr.flush()
    app.state.runner.warm()  # planarmp, OMPL and the kernels loaded once, before the first plan
    shown = f"[{args.host}]" if family == socket.AF_INET6 else args.host
    print(f"planarmp serve: http://{shown}:{port}/  (Ctrl-C stops)", flush=True)
    if not _loopback(args.host):
        sys.stderr.write(f"planarmp: warning: listening on {args.host}, not only this machine: anyone who can "
                         f"reach it can run plans here\n")
    server = _server(app, uvicorn.Config(app, log_level="warning", lifespan="off", timeout_graceful_shutdown=1))
    # uvicorn shuts down gracefully on SIGINT / SIGTERM, then raises the signal again for the
    # handlers it found: with these, the command then ends normally (status 0)
    previous = {s: signal.signal(s, _stopped) for s in (signal.SIGINT, signal.SIGTERM)}
    try:
        server.run(sockets=[sock])
    finally:
        app.state.runner.shutdown()
        sock.close()
        for s, h in previous.items():
            signal.signal(s, h)
    print("planarmp serve: stopped", flush=True)
    return 0
