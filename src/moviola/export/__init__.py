"""Exports of a frame to other programs: ``pov`` (POV-Ray 3.7 scenes, ``generate_rayfiles``)."""
