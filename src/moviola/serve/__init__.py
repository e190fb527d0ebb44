"""``moviola serve``: the playground, a web page where MDL renders live as it is typed.

The modules: ``command`` (the subcommand's flags and start-up checks), ``app`` (the
Starlette routes), ``hosts`` (the host names it answers to), ``protocols`` (uvicorn's
connections with the server's deadlines), ``session`` (one page's websocket protocol),
``pages`` (each page's folder, rate limit, render task and who may hold how many),
``uploads`` (a mesh upload, streamed to disk), ``turns`` (fair turns of clients at the render
processes), ``pool`` (the pool of warm render processes), ``worker`` (a render inside such a
process), ``warm`` (their warm-up), ``limits`` (every bound). The page itself is ``static/``
(bundled from ``web/`` in the repository). Needs the ``serve`` extra (Starlette, uvicorn,
websockets).
"""
