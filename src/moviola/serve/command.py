"""The ``moviola serve`` subcommand: its flags, its start-up checks, and the server's start.

Input: the command line (parsed by ``moviola.cli``) and its console.
Knows: that the server binds to loopback unless told otherwise, and refuses to listen on any
other address without a token (a class's scripts and files are not for the whole network), or
on every address without the names it is reached by (``--allowed-host``: it answers no other);
that a limit is a positive finite number (argparse refuses the rest: exit 2); that without
``--port`` the first free port from 8000 on is taken (the next 49 are tried), and with it a
busy port is said plainly; that the address printed is the one listened on; that SIGINT
stops it however it comes (Ctrl-C, or ``kill -INT`` from a script that started it in the
background, where the shell had it ignored); where the examples and models are by default
(the repository's ``examples/`` and ``examples/models``, when present); that the serve extra
may be missing.
Output: a running server until SIGINT or SIGTERM; ``None``, or a message saying why it cannot
start.
"""

from __future__ import annotations

import argparse
import errno
import math
import signal
import sys
import threading
from dataclasses import replace
from pathlib import Path
from typing import TYPE_CHECKING

import moviola
from moviola import settings
from moviola.errors import MissingExtra
from moviola.serve.limits import ServeLimits
from moviola.signals import STOPPED

if TYPE_CHECKING:
    import socket

# The repository's examples, next to src/ in a checkout (an editable install).
REPO_EXAMPLES = Path(moviola.__file__).resolve().parents[2] / "examples"
DEFAULT_PORT = settings.PLAYGROUND_PORT
PORT_TRIES = 50  # without --port: the default, then the next 49


def positive_int(text: str) -> int:
    try:
        value = int(text)
    except ValueError:
        value = 0
    if value <= 0:
        raise argparse.ArgumentTypeError(f"must be a positive whole number, not '{text}'")
    return value


def positive_number(text: str) -> float:
    try:
        value = float(text)
    except ValueError:
        value = math.nan
    if not math.isfinite(value) or value <= 0:
        raise argparse.ArgumentTypeError(f"must be a positive finite number, not '{text}'")
    return value


def add_flags(serve: argparse.ArgumentParser) -> None:
    """The flags of ``moviola serve`` on its subparser."""
    serve.add_argument("--host", default="127.0.0.1",
                       help="address to listen on (default 127.0.0.1: this machine only; any "
                            "other needs --token)")
    serve.add_argument("--port", type=positive_int, default=None,
                       help=f"port (default: {DEFAULT_PORT}, or the next free one)")
    serve.add_argument("--token", action="append", metavar="T",
                       help="a secret the page's address must carry (required with a --host "
                            "other than loopback; 'random' makes one); give it again for "
                            "more tokens, each then capped like an address")
    serve.add_argument("--allowed-host", action="append", default=[], metavar="NAME",
                       help="a host name or address the server is reached by, besides "
                            "loopback ones (give it again for more); it answers no other")
    serve.add_argument("--models", type=Path, metavar="DIR",
                       help="the folder scripts may read mesh files from (default: the "
                            "examples' models, when present)")
    serve.add_argument("--examples", type=Path, metavar="DIR",
                       help="the folder of example scripts the page offers (default: the "
                            "repository's examples/, when present)")
    limits = ServeLimits()
    for flag, kind, value, what in (
            ("--workers", positive_int, limits.concurrency,
             "render processes taking turns (one more is kept for a newcomer)"),
            ("--max-frames", positive_int, limits.max_frames, "frames of an animation"),
            ("--max-pixels", positive_int, limits.max_pixels, "pixels of a canvas"),
            ("--render-seconds", positive_number, limits.render_seconds,
             "seconds a render may take"),
            ("--memory-mib", positive_int, limits.memory_mib,
             "MiB of memory a render process may use"),
            ("--renders-per-second", positive_number, limits.renders_per_second,
             "renders a page may start each second"),
            ("--idle-seconds", positive_number, limits.idle_seconds,
             "seconds a page may go without an edit before it is closed"),
            ("--held-seconds", positive_number, limits.held_seconds,
             "seconds a download's reader may keep the server waiting, in all")):
        serve.add_argument(flag, type=kind, default=value, metavar="N",
                           help=f"most {what} (default {value:g})")


def limits_from(args: argparse.Namespace) -> ServeLimits:
    return replace(ServeLimits(), concurrency=args.workers, max_frames=args.max_frames,
                   max_pixels=args.max_pixels, render_seconds=args.render_seconds,
                   memory_mib=args.memory_mib, renders_per_second=args.renders_per_second,
                   idle_seconds=args.idle_seconds, held_seconds=args.held_seconds)


def loopback(host: str) -> bool:
    import ipaddress  # 2 ms: not on every ``moviola render``'s start

    if host == "localhost":
        return True
    try:
        return ipaddress.ip_address(host).is_loopback
    except ValueError:
        return False


def _every_address(host: str) -> bool:
    return host in ("0.0.0.0", "::", "")


def _tokens(given: list[str] | None) -> tuple[str, ...]:
    import secrets  # here: a render never needs it (random, hmac: ~5 ms of start-up)

    return tuple(secrets.token_urlsafe(16) if t == "random" else t for t in given or ())


def _problem(args: argparse.Namespace, tokens: tuple[str, ...]) -> str | None:
    """Why these flags cannot serve, or None."""
    if not loopback(args.host) and not tokens:
        return (f"--host {args.host} makes the playground reachable from other machines: "
                "give it a --token (or --token random) so only your class can use it")
    if _every_address(args.host) and not args.allowed_host:
        return (f"--host {args.host} listens on every address, but the server answers only "
                "the names it is told: give the name or address your class will open with "
                "--allowed-host (e.g. --allowed-host $(hostname))")
    if any(len(token) < 8 for token in tokens):
        return "a token must be at least 8 characters"
    if args.port is not None and args.port > 65535:
        return f"--port {args.port} is not a port number (1-65535)"
    for flag, folder in (("--models", args.models), ("--examples", args.examples)):
        if folder is not None and not folder.is_dir():
            return f"{flag} {folder}: no such folder"
    return None


def listen(host: str, port: int | None) -> socket.socket | str:
    """A socket bound to ``host`` and ``port`` (or the first free one from 8000 on), or why
    there is none."""
    import socket  # 5 ms of every command's start: only a server needs it

    ports = [port] if port is not None else list(range(DEFAULT_PORT, DEFAULT_PORT + PORT_TRIES))
    for tried in ports:
        try:
            family, kind, proto, _, address = socket.getaddrinfo(
                host or None, tried, type=socket.SOCK_STREAM, flags=socket.AI_PASSIVE)[0]
        except socket.gaierror:
            return f"--host {host}: no such host"
        sock = socket.socket(family, kind, proto)
        sock.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
        try:
            sock.bind(address)
        except OSError as exc:
            sock.close()
            if exc.errno == errno.EADDRINUSE and port is None:
                continue
            return _bind_problem(exc, host, tried, port is not None)
        return sock
    return (f"ports {ports[0]}-{ports[-1]} are all in use on {host}: choose a free one with "
            "--port")


def _bind_problem(exc: OSError, host: str, port: int, chosen: bool) -> str:
    if exc.errno == errno.EADDRINUSE:
        return (f"port {port} is in use on {host} (another program listens on it): choose "
                "another --port" + ("" if not chosen else ", or leave --port out to take the "
                                    "next free one"))
    if exc.errno == errno.EACCES:
        return f"port {port} needs privileges on this system: choose one above 1023"
    if exc.errno == errno.EADDRNOTAVAIL:
        return f"--host {host} is not an address of this machine"
    return f"cannot listen on {host}:{port}: {exc.strerror or exc}"


def _most_descriptors() -> None:
    """As many open files as the system lets this process have: every connection is one."""
    import resource

    soft, hard = resource.getrlimit(resource.RLIMIT_NOFILE)
    wanted = hard if hard != resource.RLIM_INFINITY else 1 << 20
    if soft != resource.RLIM_INFINITY and soft < wanted:
        resource.setrlimit(resource.RLIMIT_NOFILE, (wanted, hard))


def run(args: argparse.Namespace) -> str | None:
    """Serve until interrupted; or say why the server cannot start."""
    tokens = _tokens(args.token)
    problem = _problem(args, tokens)
    if problem is not None:
        return problem
    # Ctrl-C, or ``kill -INT`` from a script whose shell ignored SIGINT for background jobs:
    # either way it stops the server (uvicorn's own handler stops it cleanly once running).
    main = threading.current_thread() is threading.main_thread()
    previous = signal.signal(signal.SIGINT, signal.default_int_handler) if main else None
    try:
        return _serve(args, tokens)
    except KeyboardInterrupt:  # the normal way to stop: said once, then passed on
        print(STOPPED["serve"], file=sys.stderr)
        raise
    finally:
        if main:
            signal.signal(signal.SIGINT, previous)


def _serve(args: argparse.Namespace, tokens: tuple[str, ...]) -> str | None:
    try:
        import uvicorn

        from moviola.serve.app import ServeConfig, create_app
        from moviola.serve.hosts import AllowedHosts
        from moviola.serve.protocols import protocols
    except ImportError as exc:
        return str(MissingExtra("moviola serve", "serve", exc.name or "starlette"))
    examples = args.examples or (REPO_EXAMPLES if REPO_EXAMPLES.is_dir() else None)
    models = args.models or (examples / "models" if examples is not None
                             and (examples / "models").is_dir() else None)
    sock = listen(args.host, args.port)
    if isinstance(sock, str):
        return sock
    port = sock.getsockname()[1]
    names = [*args.allowed_host, *([] if _every_address(args.host) else [args.host])]
    shown = names[0] if _every_address(args.host) else args.host
    if shown in ("127.0.0.1", "::1"):
        shown = "localhost"
    elif ":" in shown:
        shown = f"[{shown}]"
    query = f"/?token={tokens[0]}" if tokens else "/"
    limits = limits_from(args)
    config = ServeConfig(tokens=tokens, models_dir=models.resolve() if models else None,
                         examples_dir=examples, limits=limits, hosts=AllowedHosts.of(names),
                         ready=f"Moviola playground: open http://{shown}:{port}{query} "
                               "(Ctrl-C to stop)")
    http, ws = protocols(limits)
    _most_descriptors()
    print("starting the render processes…", file=sys.stderr)
    # uvicorn.Server, not uvicorn.run: run swallows the KeyboardInterrupt of Ctrl-C (and of
    # SIGTERM, see moviola.signals), and the CLI needs it for the exit code (130, 143).
    server = uvicorn.Server(uvicorn.Config(
        create_app(config), log_level="warning", http=http, ws=ws,
        ws_max_size=limits.max_message_bytes, ws_ping_interval=20, ws_ping_timeout=20,
        # No compression: it would cost the event loop time and memory for every page, for
        # a quarter of the base64 of results.
        ws_per_message_deflate=False, timeout_graceful_shutdown=2))
    try:
        server.run(sockets=[sock])
    except SystemExit:  # uvicorn's way to say the application did not start
        raise RuntimeError("the render processes did not start") from None
    finally:
        sock.close()
    return None
