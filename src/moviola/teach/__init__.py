"""Teaching tools: the pipeline's stages shown (``views``), what drew a pixel (``picking``),
a scene built up command by command (``steps``), a picture compared with a reference
(``diff``), and a class's scripts as one web page (``gallery``, ``cards``, ``site``,
``runner``); ``lettering`` writes text on pictures, ``links`` puts a script in a link."""
