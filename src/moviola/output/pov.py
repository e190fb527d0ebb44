"""POV-Ray export: a frame as a POV-Ray 3.7 scene (``generate_rayfiles``, ``--format pov``).

Input: a program, a frame's index, the render settings and assets (a frame's solids are
collected by running its ops, as the ray tracer collects them: ``raytrace.build``).
Knows: POV-Ray's left-handed axes (Moviola's view space with z negated); the cameras —
orthographic for the default view, perspective from the eye — placed so that pixel centres fall
where Moviola's do; the course's Phong terms in POV-Ray's words (pigment kd, diffuse 1, ambient
ka / kd against ``ambient_light``, phong (1 - R - T) mean(ks) with phong_size shine; lights as
parallel light sources; colours / 255); a finish's reflection, transmission and ior; a texture
as the mesh's ``uv_vectors``/``uv_indices`` and an ``image_map`` with ``uv_mapping`` (bilinear;
``gamma srgb``, the scene's own, so its bytes are taken as they are) of a PNG of the image's
texels, named by its digest (``texture_name``) and written beside the scene, so POV-Ray reads
the very texels Moviola samples (POV-Ray has no mip levels: a texture seen smaller than its
texels may alias there); the background; that Moviola's arithmetic is POV-Ray's with
``assumed_gamma srgb`` (its colour values are the picture's own, as displayed): POV-Ray's
default sRGB output then writes them unchanged. POV-Ray takes the picture's size, anti-aliasing
and frames from an INI file, never from the scene (Debian's default is 800x600): ``NAME.ini``
beside each scene says them, so ``povray NAME.ini`` in its folder renders the picture Moviola
draws (to ``NAME-povray.png``); an animation's ``NAME.ini`` renders every frame through one
scene, ``NAME.pov``, that includes frame ``frame_number``'s scene. POV-Ray's anti-aliasing
(method 1, threshold 0, no jitter) traces a pixel's N x N grid and its centre too, so edge
pixels differ slightly at ``--aa`` N > 1.
Output: the scene text and the textures it names (``scene_text``, ``frame_scene``,
``frame_text``), the INI files (``still_ini``, ``animation_ini``) and the scene of every frame
(``every_frame``); the writer writes them. Lines and curves are not exported (POV-Ray draws no
lines).
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

import numpy as np

from moviola import engine
from moviola.assets import Assets
from moviola.geometry.textures import Skin, Texture
from moviola.interpreter import Interpreter
from moviola.output.keys import SCENE_KEY
from moviola.output.paths import frame_rel_parts
from moviola.program import ops
from moviola.raytrace import build as scenes
from moviola.raytrace.tracer import traced_space
from moviola.render import camera, lighting
from moviola.settings import RenderSettings


class Collector:
    """A renderer that only collects the solids (lines, curves and wireframe are not
    exported) into a ``SceneBuilder``."""

    def __init__(self, view: camera.View) -> None:
        self.view = view
        self.builder = scenes.SceneBuilder()

    def draw_mesh(self, vertices_world: np.ndarray, faces: np.ndarray, material: ops.Material,
                  shading: ops.ShadingMode, skin: Skin | None = None) -> None:
        if shading != "wireframe" and len(faces):
            self.builder.add(traced_space(self.view, vertices_world), faces, material,
                             smooth=shading != "flat", skin=skin)

    def draw_edges(self, edges_world: np.ndarray, rgb: np.ndarray) -> None:
        """Not exported."""

    def snapshot(self) -> np.ndarray:
        return np.zeros((self.view.height, self.view.width, 3), dtype=np.uint8)

    def clear(self) -> None:
        self.builder = scenes.SceneBuilder()

    def finish(self) -> None:
        """Nothing is drawn."""


def _vec(v: Sequence[float] | np.ndarray) -> str:
    """A POV-Ray vector from a view-space one (z negated: POV-Ray is left-handed)."""
    return f"<{v[0]:.10g}, {v[1]:.10g}, {-v[2]:.10g}>"


def _rgb(c: Sequence[float] | np.ndarray) -> str:
    return f"rgb <{c[0]:.6g}, {c[1]:.6g}, {c[2]:.6g}>"


def _camera(view: camera.View, z_front: float) -> str:
    w, h = view.width, view.height
    if not view.perspective:
        # Pixel i's centre is x = i (Moviola); POV-Ray's is location.x - w/2 + i + 0.5.
        return (f"camera {{ orthographic location <{w / 2 - 0.5:.10g}, {h / 2 - 0.5:.10g}, "
                f"{-z_front:.10g}> direction <0, 0, 1> right <{w}, 0, 0> up <0, {h}, 0> }}")
    # The eye at the origin (the scene is sheared to put pixel centres where Moviola's are:
    # ``_shear``).
    return (f"camera {{ perspective location <0, 0, 0> direction <0, 0, {view.focal:.10g}> "
            f"right <{w}, 0, 0> up <0, {h}, 0> }}")


def _shear(view: camera.View) -> np.ndarray:
    """``(3, 3)``: the view-space map applied to the whole scene (vertices, light directions;
    normals by its inverse transpose) for POV-Ray's perspective camera. POV-Ray casts pixel
    i's ray through x = i + 0.5 - w/2 at focal distance, Moviola through i - w/2 (y alike);
    a shear fixing the eye moves every ray onto the other's, and being linear it keeps what
    each ray hits and parallel light parallel, so silhouettes and shadows are exactly
    Moviola's. Orthographic: the identity (its camera is placed instead)."""
    if not view.perspective:
        return np.eye(3)
    k = 0.5 / view.focal  # x' = x + k d, y' = y + k d with depth d = -z
    return np.array([[1.0, 0.0, -k], [0.0, 1.0, -k], [0.0, 0.0, 1.0]])


def _texture(m: ops.Material) -> str:
    """A material's texture. Moviola's surface is (1 - R - T) Phong + R mirror + T refracted;
    POV-Ray's is (1 - T) local + R reflected + T behind, its highlight added unscaled by the
    pigment's transmit: the local terms are scaled to match, and the highlight is given its
    share (1 - R - T) itself."""
    local = (1.0 - m.reflect - m.transmit) / (1.0 - m.transmit) if m.transmit < 1 else 0.0
    kd = np.maximum(np.asarray(m.kd, dtype=np.float64), 1e-6)
    ambient = np.asarray(m.ka) / kd
    kd = kd * local
    highlight = (1.0 - m.reflect - m.transmit) * float(np.mean(m.ks))
    glass = f" transmit {m.transmit:.6g}" if m.transmit else ""
    pigment = f"pigment {{ color rgb <{kd[0]:.6g}, {kd[1]:.6g}, {kd[2]:.6g}>{glass} }}"
    finish = (f"finish {{ ambient {_rgb(ambient)} diffuse 1 phong {highlight:.6g} "
              f"phong_size {m.shine:.6g}" + (f" reflection {m.reflect:.6g}" if m.reflect
                                             else "") + " }")
    interior = f" interior {{ ior {m.ior:.6g} }}" if m.transmit else ""
    return f"texture {{ {pigment} {finish} }}{interior}"


def texture_name(texture: Texture) -> str:
    """The file a scene names for ``texture``, beside it: by its digest, so every frame
    and scene of a render shares one."""
    return f"texture-{texture.digest[:16]}.png"


def _image_map(m: ops.Material, texture: Texture) -> str:
    """A textured surface: the texel is ka and kd (ambient 1, diffuse 1 against the image)."""
    image = f'image_map {{ png "{texture_name(texture)}" gamma srgb interpolate 2 }}'
    finish = (f"finish {{ ambient rgb <1, 1, 1> diffuse 1 phong {np.mean(m.ks):.6g} "
              f"phong_size {m.shine:.6g} }}")
    return f"texture {{ uv_mapping pigment {{ {image} }} {finish} }}"


def _mesh(tris: np.ndarray, normals: np.ndarray | None, material: ops.Material,
          uvs: np.ndarray | None = None, texture: Texture | None = None) -> str:
    """One ``mesh2`` of ``tris (n, 3, 3)`` (vertices not shared; normals ``(n, 3, 3)``;
    with a ``texture``, the corners' ``uvs (n, 6)``)."""
    vertices = ",\n".join(_vec(p) for p in tris.reshape(-1, 3))
    faces = ",\n".join(f"<{3 * i}, {3 * i + 1}, {3 * i + 2}>" for i in range(len(tris)))
    parts = [f"vertex_vectors {{ {3 * len(tris)},\n{vertices} }}"]
    if normals is not None:
        parts.append(f"normal_vectors {{ {3 * len(tris)},\n"
                     + ",\n".join(_vec(n) for n in normals.reshape(-1, 3)) + " }")
    if texture is not None and uvs is not None:
        parts.append(f"uv_vectors {{ {3 * len(tris)},\n"
                     + ",\n".join(f"<{u:.10g}, {v:.10g}>" for u, v in uvs.reshape(-1, 2))
                     + " }")
    parts.append(f"face_indices {{ {len(tris)},\n{faces} }}")
    if texture is not None:
        parts.append(f"uv_indices {{ {len(tris)},\n{faces} }}")
    look = _texture(material) if texture is None else _image_map(material, texture)
    return "mesh2 {\n" + "\n".join(parts) + f"\n{look}\n}}\n"


def _groups(scene: scenes.TraceScene, materials: list[ops.Material], shear: np.ndarray
            ) -> list[str]:
    """A ``mesh2`` per material, texture and kind of normals; degenerate triangles are left
    out (they draw nothing in either renderer; POV-Ray would warn about them)."""
    tris = scene.tris.reshape(-1, 3, 3) @ shear.T
    normals = scene.normals.reshape(-1, 3, 3) @ np.linalg.inv(shear)
    face = np.cross(tris[:, 1] - tris[:, 0], tris[:, 2] - tris[:, 0])
    area = np.linalg.norm(face, axis=1)
    out = []
    kinds = sorted(set(zip(scene.mat.tolist(), scene.texture.tolist(), strict=True)))
    for index, slot in kinds:
        material = materials[index]
        texture = scene.textures[slot] if slot >= 0 else None
        for smooth in (False, True):
            pick = ((scene.mat == index) & (scene.texture == slot) & (scene.smooth == smooth)
                    & (area > 0))
            if not pick.any():
                continue
            n = None
            if smooth:  # a zero vertex normal takes its face's (POV-Ray refuses zero ones)
                n = normals[pick].copy()
                zero = np.linalg.norm(n, axis=2) == 0
                n[zero] = np.repeat((face[pick] / area[pick, None])[:, None, :], 3, axis=1)[zero]
            out.append(_mesh(tris[pick], n, material, scene.uvs[pick], texture))
    return out


def scene_text(scene: scenes.TraceScene, materials: list[ops.Material], view: camera.View,
               lights: lighting.LightingScene, max_depth: int,
               background: Sequence[int] = (0, 0, 0), key: str | None = None) -> str:
    """The POV-Ray 3.7 scene of a traced frame (``key``: the frame's, in a comment, so a
    rerun knows the scene is current)."""
    shear = _shear(view)
    head = ["#version 3.7;",
            *([f"{SCENE_KEY}{key}"] if key else []),
            f"global_settings {{ assumed_gamma srgb max_trace_level {max_depth + 1} "
            f"ambient_light {_rgb(lights.ambient / 255.0)} }}",
            f"background {{ color {_rgb(np.asarray(background) / 255.0)} }}",
            _camera(view, scene.z_max + 1.0 + 1e-3 * abs(scene.z_max))]
    for direction, color in zip(lights.light_dirs @ shear.T, lights.light_colors, strict=True):
        head.append(f"light_source {{ {_vec(direction * 1e7)} color {_rgb(color / 255.0)} "
                    "parallel point_at <0, 0, 0> }")
    return "\n".join(head) + "\n" + "".join(_groups(scene, materials, shear))


def frame_scene(program: ops.Program, index: int, settings: RenderSettings,
                assets: Assets, key: str | None = None) -> tuple[str, tuple[Texture, ...]]:
    """The scene of frame ``index`` (its solids as they stand at the end of the frame) and
    the textures it names (each to be written as ``texture_name`` beside it)."""
    view = engine.view_of(program, *settings.canvas(program))
    collector = Collector(view)
    with np.errstate(all="ignore"):
        Interpreter(collector, settings.steps, assets).run(program, program.knobs.at(index))
    built = collector.builder.build()
    return scene_text(built, list(collector.builder.materials), view,
                      engine.lights_of(program), settings.max_depth, settings.background,
                      key), built.textures


def frame_text(program: ops.Program, index: int, settings: RenderSettings,
               assets: Assets, key: str | None = None) -> str:
    """The scene of frame ``index`` (``frame_scene`` without its textures)."""
    return frame_scene(program, index, settings, assets, key)[0]


def _ini(scene: str, picture: str, program: ops.Program, settings: RenderSettings,
         more: Sequence[str] = ()) -> str:
    """An INI file that renders ``scene`` (a file name in the INI's folder) to ``picture``."""
    width, height = settings.canvas(program)
    aa = settings.aa
    antialias = (["Antialias=On", "Sampling_Method=1", "Antialias_Threshold=0.0",
                  f"Antialias_Depth={aa}", "Jitter=Off"] if aa > 1 else ["Antialias=Off"])
    return "\n".join([
        f"; Made by Moviola: 'povray {Path(scene).stem}.ini' in this folder renders {scene} "
        f"as Moviola draws it, to {picture}",
        f'Input_File_Name="{scene}"', f'Output_File_Name="{picture}"', "Output_File_Type=N",
        "Output_Alpha=Off", "Display=Off", f"Width={width}", f"Height={height}", *antialias,
        "File_Gamma=sRGB", *more, ""])


def still_ini(scene_rel: str, program: ops.Program, settings: RenderSettings) -> str:
    """The INI file beside a still's scene ``scene_rel`` (``pic.pov`` → ``pic-povray.png``)."""
    name = Path(scene_rel).name
    return _ini(name, f"{Path(name).stem}-povray.png", program, settings)


def animation_ini(scene_rel: str, program: ops.Program, settings: RenderSettings) -> str:
    """The INI file that renders every frame of an animation through ``every_frame``'s scene
    ``scene_rel`` (POV-Ray numbers its pictures ``NAME-povray0.png`` …; with ``--frames`` the
    frames of the range)."""
    name = Path(scene_rel).name
    last = program.frames - 1
    frames = ["Initial_Frame=0", f"Final_Frame={last}", "Initial_Clock=0",
              f"Final_Clock={last}"]  # clock: the frame number too
    if settings.frame_range is not None:
        start, stop = settings.frame_range
        frames += [f"Subset_Start_Frame={start}",
                   f"Subset_End_Frame={min(stop, program.frames) - 1}"]
    return _ini(name, f"{Path(name).stem}-povray.png", program, settings, frames)


def every_frame(program: ops.Program, name: str | None) -> str:
    """The scene of every frame: frame ``frame_number``'s scene, included (the frames'
    scenes are in the same folder: ``NAME000.pov`` …)."""
    before, digits, after = frame_rel_parts(program, name)  # after: ….png
    return ("#version 3.7;\n// Made by Moviola: frame frame_number of the animation, rendered "
            "by the .ini beside it\n"
            f"#include concat({_string(Path(before).name)}, str(frame_number, -{digits}, 0), "
            f"{_string(after[:-len('.png')] + '.pov')})\n")


def _string(text: str) -> str:
    """A POV-Ray string literal of ``text`` (a file name may hold quotes or backslashes)."""
    return '"' + text.replace("\\", "\\\\").replace('"', '\\"') + '"'
