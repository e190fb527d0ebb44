"""The hot loops, compiled ahead of time by Cython: each ``*.pyx`` here is a C extension built
by ``setup.py`` (typed memoryviews, loops without the GIL so frames render in parallel on
threads) with a ``.pyi`` stub for type checkers; the only compiled code of the rasterizer.

Input: a canvas's ``color: (H, W, 3) uint8`` and ``zbuf: (H, W) float64`` arrays (written in
place) and whole batches of primitives in screen space: ``edges (n, 2, 3)``, or indexed meshes
``(V, 3)`` points + ``faces (F, 3) int32`` (culled in the kernel) (x = column, y up, z larger =
nearer; pixel centres at integer coordinates). Meshes reach the kernels already clipped to the
near plane.
Knows: the conventions of ``canvas.py``; nothing about shapes, cameras or the operation list.
Output: pixels written where ``z >= zbuf`` (ties go to the later draw), clipped to the canvas.

One module per loop: ``lines`` (Bresenham with z), ``triangles`` (scanline fill of a mesh's
faces: one kernel each for flat, Gouraud and Phong, and one textured), ``meshes`` (the faces
of an indexed mesh: gather and cull, wireframe, vertex normals), ``gif`` (the GIF encoder's
loops, hot in the animation pipeline: the changed box, each pixel's palette entry, LZW);
``scalars.pxd`` holds the limits and scalar helpers they share, ``meshes.pxd`` the face
helpers (inline, compiled into each caller), ``lines.pxd`` the segment the wireframe draws and
``texels.pxd`` the texture sampling (the ray tracer's too).

Layout: each idea once — one triangle setup (``_setup``), one span (``_span``), one fill per
kind of pixel (``_fill_flat``; ``_fill_interpolated`` for Gouraud and Phong), one lighting of
a normal (``_phong``, lights packed as ``(L, 6)``: direction, colour), one face
gather-and-cull (``_face``); the kernels only loop over them.

Rules every kernel keeps (built without bounds checks unless ``MOVIOLA_BOUNDSCHECK=1``, so
memory safety is theirs): every write is clipped to the canvas; primitives with non-finite
coordinates, or beyond +-8e307 (where a difference of two would overflow), are skipped; loop
ranges are clamped in float before any conversion to int, so
coordinates like +-1e300 cost O(canvas), never O(1e300). No fast-math and no fused
multiply-add (``-ffp-contract=off``): results are deterministic, the same IEEE operations in
the same order on every platform. Each entry point checks the shapes it indexes by (a
``ValueError``); the memoryview types check dtype and C-contiguity (wrappers convert first).
Slow obvious twins of every kernel live in ``tests/naive.py``.
"""

try:
    from moviola.render._kernels.gif import (
        GIF_CELLS,
        gif_changed_box,
        gif_indices_kernel,
        gif_lzw_kernel,
    )
    from moviola.render._kernels.lines import segments_kernel
    from moviola.render._kernels.meshes import vertex_normals_kernel, wireframe_kernel
    from moviola.render._kernels.triangles import (
        flat_kernel,
        gouraud_kernel,
        phong_kernel,
        textured_kernel,
    )
except ModuleNotFoundError as missing:  # a checkout whose extensions were never built
    raise ImportError(
        "Moviola's compiled kernels are not built: run `pip install -e .` in the checkout "
        "(or `python setup.py build_ext --inplace`); a C compiler is needed") from missing

__all__ = ["GIF_CELLS", "flat_kernel", "gif_changed_box", "gif_indices_kernel", "gif_lzw_kernel",
           "gouraud_kernel", "phong_kernel", "segments_kernel", "textured_kernel",
           "vertex_normals_kernel", "wireframe_kernel"]
