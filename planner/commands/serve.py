"""``magicwear serve``: the risk query service over HTTP (FastAPI on uvicorn)."""

from __future__ import annotations

import socket

from planner.commands.risk import add_model_argument, model_of

#: On SIGINT or SIGTERM the server stops accepting connections and gives the
#: requests in flight this long to finish [s] before it cancels them.
SHUTDOWN_TIMEOUT_S = 30.0


def add_parser(subparsers) -> None:
    parser = subparsers.add_parser(
        "serve", help="serve curve risk queries as an HTTP JSON API",
        description="An HTTP JSON API on the surrogate model and the planner's web page at /: "
                    "POST /risk (one curve or a list), GET /curves and GET /curves/{id} "
                    "(curves of --network), GET /plan, GET /plan/curves/{id} and "
                    "GET /plan/report (the folder of --plan), GET /model, GET /health.  The "
                    "model, the network and the plan are loaded once, at start-up; one "
                    "worker process; a stop (Ctrl-C, SIGTERM) lets requests in flight finish.")
    parser.add_argument("--host", default="127.0.0.1", help="address to listen on")
    parser.add_argument("--port", type=int, default=8000,
                        help="TCP port to listen on (0: any free port)")
    add_model_argument(parser)
    parser.add_argument("--network", default=None,
                        help="network table (CSV, Parquet or JSON) whose curves GET /curves "
                             "and GET /curves/{id} answer")
    parser.add_argument("--plan", default=None,
                        help="plan folder written by magicwear plan --out DIR, which GET /plan "
                             "answers")
    parser.set_defaults(run=run)


def listening_socket(host: str, port: int) -> socket.socket:
    """A TCP socket bound to ``(host, port)``, so a port in use fails before any loading.

    Raises
    ------
    ValueError
        A port outside 0-65535.
    OSError
        One line: the address cannot be used (in use, not local, unknown host).
    """
    if not 0 <= port <= 65535:
        raise ValueError(f"--port must be between 0 and 65535 (got {port})")
    try:
        family, kind, protocol = socket.getaddrinfo(host, port, type=socket.SOCK_STREAM,
                                                    proto=socket.IPPROTO_TCP)[0][:3]
        # The TCP protocol number matters: asyncio sets TCP_NODELAY only on sockets that
        # carry it, and without it small answers wait out the client's delayed ACK (40 ms).
        sock = socket.socket(family, kind, protocol)
    except OSError as error:
        raise OSError(f"cannot listen on {host}:{port}: {error.strerror or error}") from None
    sock.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
    try:
        sock.bind((host, port))
    except OSError as error:
        sock.close()
        raise OSError(f"cannot listen on {host}:{port}: {error.strerror or error}") from None
    return sock


def server_config(app):
    """The uvicorn configuration of the service: quiet, lifespan on, and a graceful
    shutdown that lets requests in flight finish within :data:`SHUTDOWN_TIMEOUT_S`.

    Parameters
    ----------
    app : FastAPI
        :func:`planner.service.create_app`.

    Returns
    -------
    uvicorn.Config
    """
    import uvicorn

    return uvicorn.Config(app, log_level="warning", access_log=False, lifespan="on",
                          timeout_graceful_shutdown=SHUTDOWN_TIMEOUT_S)


def run(args) -> int:
    """``magicwear serve``: bind the port, load ``--model`` and the network, serve until stopped.

    Parameters
    ----------
    args : argparse.Namespace
        The options of :func:`add_parser`.

    Returns
    -------
    int
        Exit status 0 once the server stops (a port in use, a bad model path or
        plan folder raises a one-line ``OSError`` or ``ValueError`` before
        anything is served).
    """
    import uvicorn

    from planner.network import load_network
    from planner.service import create_app
    from planner.service.plan_view import PlanView

    sock = listening_socket(args.host, args.port)
    try:
        model = model_of(args)
        network = load_network(args.network)[0] if args.network else None
        plan = PlanView.load(args.plan) if args.plan else None
        app = create_app(model, network, plan)
        host, port = sock.getsockname()[:2]
        version = model.card_.get("version")
        served = (args.model or "shipped default") + (f", version {version}" if version else "")
        if args.fidelity_correction:
            served += f", fidelity correction {args.fidelity_correction}"
        loaded = f", {network.curve_id.nunique()} curves" if network is not None else ""
        loaded += f", plan {plan.path}" if plan is not None else ""
        print(f"magicwear serve: http://{host}:{port} (model {served}{loaded})", flush=True)
        uvicorn.Server(server_config(app)).run(sockets=[sock])
    finally:
        sock.close()
    return 0
