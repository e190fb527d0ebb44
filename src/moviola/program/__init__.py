"""The program: the boundary between the compiler and everything that draws.

Input: nothing (plain data types, built by the compiler or by ``moviola.scene``).
Knows: every operation the engine performs (``ops``), the compiled ``Program``, its knob table,
materials, lights and camera. Imports NumPy and ``moviola.diagnostics`` only, so the renderer,
the interpreter and every backend depend on it and never on the compiler.
Output: the types, re-exported here: ``from moviola.program import Program, ops``.
"""

from moviola.program import ops
from moviola.program.ops import Camera, KnobTable, Light, Material, Op, Program

__all__ = ["Camera", "KnobTable", "Light", "Material", "Op", "Program", "ops"]
