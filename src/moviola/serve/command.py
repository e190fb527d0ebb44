"""The ``moviola serve`` subcommand: its flags, its start-up checks, and the server's start.

Input: the command line (parsed by ``moviola.cli``) and its console.
Knows: that the server binds to loopback unless told otherwise, and refuses to listen on any
other address without a token (a class's scripts and files are not for the whole network);
where the examples and models are by default (the repository's ``examples/`` and
``examples/models``, when present); that the serve extra may be missing.
Output: a running server until Ctrl-C; ``None``, or a message saying why it cannot start.
"""

from __future__ import annotations

import argparse
import sys
from dataclasses import replace
from pathlib import Path

import moviola
from moviola.serve.limits import ServeLimits

# The repository's examples, next to src/ in a checkout (an editable install).
REPO_EXAMPLES = Path(moviola.__file__).resolve().parents[2] / "examples"


def add_flags(serve: argparse.ArgumentParser) -> None:
    """The flags of ``moviola serve`` on its subparser."""
    serve.add_argument("--host", default="127.0.0.1",
                       help="address to listen on (default 127.0.0.1: this machine only; any "
                            "other needs --token)")
    serve.add_argument("--port", type=int, default=8000, help="port (default 8000)")
    serve.add_argument("--token", help="a secret the page's address must carry (required "
                       "with a --host other than loopback; 'random' makes one)")
    serve.add_argument("--models", type=Path, metavar="DIR",
                       help="the folder scripts may read mesh files from (default: the "
                            "examples' models, when present)")
    serve.add_argument("--examples", type=Path, metavar="DIR",
                       help="the folder of example scripts the page offers (default: the "
                            "repository's examples/, when present)")
    limits = ServeLimits()
    for flag, kind, value, what in (
            ("--workers", int, limits.concurrency, "render processes (renders at once)"),
            ("--max-frames", int, limits.max_frames, "frames of an animation"),
            ("--max-pixels", int, limits.max_pixels, "pixels of a canvas"),
            ("--render-seconds", float, limits.render_seconds, "seconds a render may take"),
            ("--memory-mib", int, limits.memory_mib, "MiB of memory a render process may use"),
            ("--renders-per-second", float, limits.renders_per_second,
             "renders a page may start each second")):
        serve.add_argument(flag, type=kind, default=value, metavar="N",
                           help=f"most {what} (default {value})")


def limits_from(args: argparse.Namespace) -> ServeLimits:
    return replace(ServeLimits(), concurrency=args.workers, max_frames=args.max_frames,
                   max_pixels=args.max_pixels, render_seconds=args.render_seconds,
                   memory_mib=args.memory_mib, renders_per_second=args.renders_per_second)


def loopback(host: str) -> bool:
    import ipaddress  # 2 ms: not on every ``moviola render``'s start

    if host == "localhost":
        return True
    try:
        return ipaddress.ip_address(host).is_loopback
    except ValueError:
        return False


def run(args: argparse.Namespace) -> str | None:
    """Serve until interrupted; or say why the server cannot start."""
    import secrets  # here: a render never needs it (random, hmac: ~5 ms of start-up)

    token = secrets.token_urlsafe(16) if args.token == "random" else args.token
    if not loopback(args.host) and not token:
        return (f"--host {args.host} makes the playground reachable from other machines: "
                "give it a --token (or --token random) so only your class can use it")
    if token is not None and len(token) < 8:
        return "the token must be at least 8 characters"
    if min(args.workers, args.max_frames, args.max_pixels, args.render_seconds,
           args.memory_mib, args.renders_per_second) <= 0:
        return "the limits must be positive numbers"
    if not 0 < args.port < 65536:
        return f"--port {args.port} is not a port number (1-65535)"
    examples = args.examples or (REPO_EXAMPLES if REPO_EXAMPLES.is_dir() else None)
    models = args.models or (examples / "models" if examples is not None
                             and (examples / "models").is_dir() else None)
    for flag, folder in (("--models", args.models), ("--examples", args.examples)):
        if folder is not None and not folder.is_dir():
            return f"{flag} {folder}: no such folder"
    try:
        import uvicorn

        from moviola.serve.app import ServeConfig, create_app
    except ImportError as exc:
        return (f"moviola serve needs the serve extra ({exc.name} is missing): "
                "pip install 'moviola[serve]'")
    shown = "localhost" if args.host in ("127.0.0.1", "::1") else args.host
    query = f"/?token={token}" if token else "/"
    config = ServeConfig(token=token, models_dir=models.resolve() if models else None,
                         examples_dir=examples, limits=limits_from(args),
                         ready=f"Moviola playground: open http://{shown}:{args.port}{query} "
                               "(Ctrl-C to stop)")
    print("starting the render processes…", file=sys.stderr)
    # uvicorn.Server, not uvicorn.run: run swallows the KeyboardInterrupt of Ctrl-C (and of
    # SIGTERM, see moviola.signals), and the CLI needs it for the exit code (130, 143).
    server = uvicorn.Server(uvicorn.Config(
        create_app(config), host=args.host, port=args.port, log_level="warning",
        ws="websockets-sansio", ws_max_size=config.limits.max_message_bytes,
        timeout_graceful_shutdown=2))
    try:
        server.run()
    except KeyboardInterrupt:  # the normal way to stop: said once, then passed on
        print("stopped serving", file=sys.stderr)
        raise
    if not server.started:  # uvicorn has said why (the port is taken, …)
        return f"could not serve on {args.host}:{args.port}"
    return None
