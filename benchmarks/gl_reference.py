"""The reference renderer for benchmarks: OpenGL on the CPU (Mesa llvmpipe) through moderngl/EGL.

Input: an indexed mesh in object space, a model matrix per frame, a canvas size, lights.
Knows: how to draw it the way a GPU driver would — upload once, per frame set the matrix, draw
with a depth test and per-vertex (Gouraud) Phong lighting, read the pixels back.
Output: ``(H, W, 3) uint8`` frames (row 0 the top row), so the benchmark can time and compare.

Benchmarks only: moderngl is the ``bench`` extra, never a runtime dependency.
"""

from __future__ import annotations

import numpy as np

VERTEX_SHADER = """
#version 330
uniform mat4 model;
uniform vec2 canvas;
uniform vec3 light_dir;
uniform vec3 light_color;
uniform vec3 ambient;
uniform mat3 material;  // columns: ka, kd, ks (rgb each)
in vec3 in_pos;
in vec3 in_normal;
out vec3 color;
void main() {
    vec4 world = model * vec4(in_pos, 1.0);
    vec3 n = normalize(mat3(model) * in_normal);
    // Orthographic 1:1 view, as MDL's default: pixel x, y; larger z nearer.
    gl_Position = vec4(world.x / canvas.x * 2.0 - 1.0, world.y / canvas.y * 2.0 - 1.0,
                       -world.z / 10000.0, 1.0);
    float ndl = dot(n, light_dir);
    vec3 r = 2.0 * ndl * n - light_dir;
    float spec = pow(max(r.z, 0.0), 4.0);
    color = ambient * material[0] + light_color * (material[1] * max(ndl, 0.0)
            + material[2] * spec);
    color = clamp(color / 255.0, 0.0, 1.0);
}
"""

FRAGMENT_SHADER = """
#version 330
in vec3 color;
out vec4 frag;
void main() { frag = vec4(color, 1.0); }
"""


class GLReference:
    """One EGL context; meshes uploaded once; ``render(draws)`` draws a frame and reads it back."""

    def __init__(self, width: int, height: int, light_dir: np.ndarray, light_color: np.ndarray,
                 ambient: np.ndarray) -> None:
        import moderngl

        self.ctx = moderngl.create_standalone_context(backend="egl")
        self.width, self.height = width, height
        self.prog = self.ctx.program(vertex_shader=VERTEX_SHADER, fragment_shader=FRAGMENT_SHADER)
        self.prog["canvas"].value = (float(width), float(height))
        self.prog["light_dir"].value = tuple(float(v) for v in light_dir)
        self.prog["light_color"].value = tuple(float(v) for v in light_color)
        self.prog["ambient"].value = tuple(float(v) for v in ambient)
        self.fbo = self.ctx.simple_framebuffer((width, height), components=3)
        self.ctx.enable(moderngl.DEPTH_TEST | moderngl.CULL_FACE)
        self.meshes: list[object] = []

    def add_mesh(self, vertices: np.ndarray, faces: np.ndarray, normals: np.ndarray) -> int:
        """Upload a mesh in object space once; returns its handle."""
        data = np.hstack([vertices, normals]).astype("f4")
        vbo = self.ctx.buffer(data.tobytes())
        ibo = self.ctx.buffer(np.ascontiguousarray(faces, dtype="i4").tobytes())
        vao = self.ctx.vertex_array(self.prog, [(vbo, "3f 3f", "in_pos", "in_normal")], ibo)
        self.meshes.append(vao)
        return len(self.meshes) - 1

    def render(self, draws: list[tuple[int, np.ndarray, np.ndarray]]) -> np.ndarray:
        """Draw ``(mesh handle, model (4, 4), material (3, 3))`` calls; return the image."""
        self.fbo.use()
        self.fbo.clear(0.0, 0.0, 0.0, 1.0, depth=1.0)
        for handle, model, material in draws:
            # GLSL matrices are column-major: pass the transpose of our row-major arrays.
            self.prog["model"].write(np.ascontiguousarray(model.T, dtype="f4").tobytes())
            self.prog["material"].write(np.ascontiguousarray(material, dtype="f4").tobytes())
            self.meshes[handle].render()  # type: ignore[attr-defined]
        raw = self.fbo.read(components=3, alignment=1)
        image = np.frombuffer(raw, dtype=np.uint8).reshape(self.height, self.width, 3)
        return image[::-1]  # GL's row 0 is the bottom row

    def renderer_name(self) -> str:
        return str(self.ctx.info["GL_RENDERER"])
