"""``moviola serve``: the playground, a web page where MDL renders live as it is typed.

The modules: ``command`` (the subcommand's flags and start-up checks), ``app`` (the
Starlette routes), ``session`` (one page's websocket protocol), ``pages`` (each page's
folder, rate limit and render task), ``render`` (the pool of warm render processes), ``job``
(a render inside such a process), ``warm`` (their warm-up), ``limits`` (every bound). The
page itself is ``static/`` (bundled from ``web/`` in the repository). Needs the ``serve``
extra (Starlette, uvicorn, websockets).
"""
