"""Moviola: compile MDL scripts and render them with a fast software rasterizer."""

from __future__ import annotations

__version__ = "0.1.0"

__all__ = ["__version__"]
