"""Teaching tools: what drew a pixel (``picking``), a scene built up command by command
(``steps``), a picture compared with a reference (``diff``), and a class's scripts as one web
page (``gallery``, ``cards``, ``site``, ``runner``); ``links`` puts a script in a link. The
pipeline views are renderers (``moviola.render.views``), which the engine builds below these
tools."""
