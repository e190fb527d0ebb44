"""Everything a render writes: where files go (``naming``, ``paths``), the frame keys that
make a rerun skip current frames (``keys``), the writer (``writer``), the animation file
(``animation``), the image codecs (``images``), atomic confined files (``files``), the
POV-Ray export (``pov``) and what a format cannot honour (``caveats``)."""
