"""What a picture must show, derived from a scene's geometry: each check lists what is wrong.

Input: a :class:`scenes.Scene` and the ``(500, 500, 3) uint8`` picture Moviola drew of it.
Knows: where MDL.md's conventions put each shape (``scenes``), and what can be read off a flat
or wireframe picture: the colour of each visible face of a box, the extent of each shape, whether
a torus's hole is seen at its centre, where a sphere's highlight is, which pole of a wireframe
sphere faces the viewer.
Output: a list of failures, one line each (empty when the picture shows what it must).
"""

from __future__ import annotations

import numpy as np

from fidelity.scenes import (
    BOX_FACES,
    DEFAULT_MATERIAL,
    SIZE,
    Box,
    Op,
    Scene,
    Shape,
    Sphere,
    Torus,
    Vec,
    box_corners,
    flat,
    linear,
    pixel,
    placed,
    to_world,
)

COLOUR_TOLERANCE = 3  # the reference's ±2, and one more for a truncation that falls either way
EXTENT_TOLERANCE = 2.0  # pixel centres, and the thin tip of a triangle at a corner
MARGIN = 4  # never judge a pixel this close to an edge that decides it


def _label(shape: Shape, chain: tuple[Op, ...]) -> str:
    ops = ", ".join(" ".join(map(str, op)) for op in chain)
    return f"{type(shape).__name__.lower()} under {ops}"


def extent(shape: Shape, chain: tuple[Op, ...]) -> np.ndarray:
    """``(x0, x1, y0, y1)`` in world units: the transformed shape's extent on the canvas."""
    a = linear(chain)
    if isinstance(shape, Box):
        corners = to_world(chain, box_corners(shape))
        return np.array([corners[:, 0].min(), corners[:, 0].max(),
                         corners[:, 1].min(), corners[:, 1].max()])
    centre = to_world(chain, np.array([shape.centre]))[0]
    half = []
    for row in a[:2]:  # the support of the shape in directions x and y: row = Aᵀ e
        if isinstance(shape, Sphere):
            half.append(abs(shape.radius) * np.linalg.norm(row))
        else:  # the ring lies in the x–z plane: R |u in x–z| + r |u|
            half.append(shape.ring * np.hypot(row[0], row[2]) + shape.tube * np.linalg.norm(row))
    return np.array([centre[0] - half[0], centre[0] + half[0],
                     centre[1] - half[1], centre[1] + half[1]])


def layout_problems(scene: Scene) -> list[str]:
    """Shapes must lie inside the canvas and apart, so each can be judged on its own."""
    boxes = [(extent(s, c), _label(s, c)) for s, c in placed(scene)]
    problems = [f"{label} leaves the canvas" for e, label in boxes
                if e[0] < MARGIN or e[2] < MARGIN or e[1] > SIZE - 1 - MARGIN
                or e[3] > SIZE - 1 - MARGIN]
    for i, (e, label) in enumerate(boxes):
        for f, other in boxes[i + 1:]:
            if (e[0] < f[1] + 2 * MARGIN and f[0] < e[1] + 2 * MARGIN
                    and e[2] < f[3] + 2 * MARGIN and f[2] < e[3] + 2 * MARGIN):
                problems.append(f"{label} and {other} overlap")
    return problems


def extent_problems(scene: Scene, image: np.ndarray) -> list[str]:
    """The drawn pixels around each shape span exactly the shape's transformed extent."""
    drawn = image.any(axis=-1)
    problems = []
    for shape, chain in placed(scene):
        x0, x1, y0, y1 = expected = extent(shape, chain)
        # The window holds this shape alone (layout_problems), rows counted from the top.
        cols = slice(max(int(x0) - MARGIN, 0), int(x1) + MARGIN + 1)
        rows = slice(max(SIZE - 1 - int(y1) - MARGIN, 0), SIZE - int(y0) + MARGIN)
        ys, xs = np.nonzero(drawn[rows, cols])
        if not len(xs):
            problems.append(f"{_label(shape, chain)}: nothing drawn")
            continue
        xs, ys = xs + cols.start, SIZE - 1 - (ys + rows.start)
        got = np.array([xs.min(), xs.max(), ys.min(), ys.max()])
        if np.abs(got - expected).max() > EXTENT_TOLERANCE:
            problems.append(f"{_label(shape, chain)}: drawn over x {got[0]}…{got[1]}, "
                            f"y {got[2]}…{got[3]}; expected {np.round(expected, 1).tolist()}")
    return problems


def _inset(polygon: np.ndarray, point: np.ndarray) -> float:
    """Distance from ``point (2,)`` to the nearest edge line of convex ``polygon (n, 2)``."""
    nearest = np.inf
    for p, q in zip(polygon, np.roll(polygon, -1, axis=0), strict=True):
        edge = q - p
        cross = edge[0] * (point - p)[1] - edge[1] * (point - p)[0]
        nearest = min(nearest, abs(cross) / np.linalg.norm(edge))
    return float(nearest)


def judge_box(box: Box, chain: tuple[Op, ...], image: np.ndarray,
              material: tuple[Vec, Vec, Vec] = DEFAULT_MATERIAL) -> tuple[list[str], list[str]]:
    """The faces of ``box`` that can be judged, and what is wrong with them.

    A face turned towards the viewer shows, around its projected centre, its flat colour.
    """
    corners = to_world(chain, box_corners(box))
    judged, problems = [], []
    for face, idx in BOX_FACES.items():
        quad = corners[list(idx)]
        normal = np.cross(quad[1] - quad[0], quad[2] - quad[0])
        centre = quad.mean(axis=0)
        if normal[2] <= 0.2 * np.linalg.norm(normal) or _inset(quad[:, :2], centre[:2]) < MARGIN:
            continue  # turned away, or too thin on screen to judge
        expected = flat(normal, material)
        row, col = pixel(centre)
        window = image[row - 1:row + 2, col - 1:col + 2].reshape(-1, 3).astype(float)
        judged.append(face)
        if np.abs(window - expected).max() > COLOUR_TOLERANCE:
            problems.append(f"{_label(box, chain)}: {face} face at ({col}, {row}) is "
                            f"{window[4].astype(int).tolist()}, expected "
                            f"{expected.astype(int).tolist()}")
    return judged, problems


def box_face_problems(scene: Scene, image: np.ndarray, min_faces: int = 1) -> list[str]:
    """Every box shows each face its turn brings forward in that face's colour (``judge_box``)."""
    problems = []
    for shape, chain in placed(scene):
        if isinstance(shape, Box):
            material = scene.materials.get(shape.material, DEFAULT_MATERIAL)
            judged, wrong = judge_box(shape, chain, image, material)
            problems += wrong
            if len(judged) < min_faces:
                problems.append(f"{_label(shape, chain)}: only {judged} can be judged")
    return problems


def holes(scene: Scene) -> list[tuple[Torus, tuple[Op, ...], float]]:
    """Each unscaled torus with R |axis_z| − r: positive when its hole shows at its centre.

    A ray along z through the centre, at angle α to the unit axis, passes the ring's circle at
    distance R |cos α| at the nearest: it misses the tube iff R |cos α| > r.
    """
    found = []
    for shape, chain in placed(scene):
        if isinstance(shape, Torus) and not any(op[0] == "scale" for op in chain):
            axis = linear(chain) @ np.array([0.0, 1.0, 0.0])
            found.append((shape, chain, shape.ring * abs(axis[2]) / np.linalg.norm(axis)
                          - shape.tube))
    return found


def hole_problems(scene: Scene, image: np.ndarray) -> list[str]:
    """A torus shows its hole at its centre exactly when ``holes`` says so."""
    problems = []
    for shape, chain, seen_through in holes(scene):
        if abs(seen_through) < MARGIN:
            problems.append(f"{_label(shape, chain)}: too close to the limit to judge")
            continue
        row, col = pixel(to_world(chain, np.array([shape.centre]))[0])
        window = image[row - 1:row + 2, col - 1:col + 2].any(axis=-1)
        if seen_through > 0 and window.any():
            problems.append(f"{_label(shape, chain)}: the hole at ({col}, {row}) is drawn over")
        if seen_through < 0 and not window.all():
            problems.append(f"{_label(shape, chain)}: no tube at the centre ({col}, {row})")
    return problems


def brightest_normal(material: tuple[Vec, Vec, Vec]) -> tuple[np.ndarray, np.ndarray]:
    """The unit normal facing the viewer whose flat colour is brightest, and that colour."""
    polar, azimuth = np.meshgrid(np.linspace(0, np.pi / 2, 181), np.linspace(0, 2 * np.pi, 721))
    normals = np.stack([np.sin(polar) * np.cos(azimuth), np.sin(polar) * np.sin(azimuth),
                        np.cos(polar)], -1).reshape(-1, 3)
    colours = flat(normals, material)
    best = int(np.argmax(colours.sum(axis=1)))
    return normals[best], colours[best]


def highlight_problems(scene: Scene, image: np.ndarray,
                       material: tuple[Vec, Vec, Vec]) -> list[str]:
    """A sphere (unscaled), however turned, is brightest where its normal is ``brightest_normal``.

    Lighting happens in world space, after the turn: the highlight stays on the side of the
    light, in the same place on every sphere.
    """
    normal, colour = brightest_normal(material)
    problems = []
    for shape, chain in placed(scene):
        if not isinstance(shape, Sphere) or any(op[0] == "scale" for op in chain):
            continue
        centre, r = to_world(chain, np.array([shape.centre]))[0], shape.radius
        row, col = pixel(centre)
        patch = image[row - int(r):row + int(r) + 1, col - int(r):col + int(r) + 1]
        total = patch.astype(int).sum(axis=-1)
        peak = np.argwhere(total >= total.max() - 1).mean(axis=0)  # (row, col) in the patch
        found = np.array([peak[1] - int(r), int(r) - peak[0]])  # world offset from the centre
        want = r * normal[:2]
        brightest = patch.reshape(-1, 3)[np.argmax(total)]
        if np.linalg.norm(found - want) > 0.08 * r + 2:
            problems.append(f"{_label(shape, chain)}: highlight at offset {found.round(1)}, "
                            f"expected {want.round(1)}")
        if np.abs(brightest.astype(float) - colour).max() > COLOUR_TOLERANCE:
            problems.append(f"{_label(shape, chain)}: brightest {brightest.tolist()}, "
                            f"expected {colour.astype(int).tolist()}")
    return problems


def _density(drawn: np.ndarray, point: np.ndarray, radius: int = 6) -> float:
    row, col = pixel(point)
    dy, dx = np.mgrid[-radius:radius + 1, -radius:radius + 1]
    disc = dx * dx + dy * dy <= radius * radius
    return float(drawn[row - radius:row + radius + 1, col - radius:col + radius + 1][disc].mean())


def pole_problems(scene: Scene, image: np.ndarray) -> list[str]:
    """In wireframe, the pole (x ± R in object space) that faces the viewer is solid with lines.

    Near a pole the ``steps`` meridians are 2πρ/steps apart at distance ρ, under a pixel for
    ρ < 16 at 100 steps: a disc of radius 6 there is covered. Elsewhere lines are πR/steps
    (≥ 3 px) apart and leave gaps: so at the pole's mirror image through the centre (where the
    pole would be had the turn gone the other way) the disc must show black.
    """
    drawn = image.any(axis=-1)
    problems = []
    for shape, chain in placed(scene):
        if not isinstance(shape, Sphere):
            continue
        centre = to_world(chain, np.array([shape.centre]))[0]
        offsets = np.array([[shape.radius, 0.0, 0.0], [-shape.radius, 0.0, 0.0]])
        poles = to_world(chain, np.array(shape.centre) + offsets)
        front = poles[np.argmax(poles[:, 2])]
        if front[2] - centre[2] < 0.4 * shape.radius:
            problems.append(f"{_label(shape, chain)}: the pole is too near the rim to judge")
            continue
        at_pole, mirrored = _density(drawn, front), _density(drawn, 2 * centre - front)
        if at_pole < 0.95 or mirrored > 0.85:
            problems.append(f"{_label(shape, chain)}: lines at the pole {front[:2].round()} cover "
                            f"{at_pole:.2f}, at its mirror image {mirrored:.2f}")
    return problems
